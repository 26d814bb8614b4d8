"""OT fusion against an independent reference: the maps ``align_layers`` finds are the optimal
assignments ``scipy.optimize.linear_sum_assignment`` finds on a ground cost built here by hand (squared
distances of incoming weights with the bias as one more coordinate, each layer's incoming weights
first re-ordered by the previous layer's assignment), including neurons that only the bias tells
apart; and properties that hold for every width, depth, permutation and weight (Hypothesis)."""
import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from renaissance.fusion.transport import align_layers, fuse, neurons_moved, transport_map


def random_layers(sizes, seed):
    g = torch.Generator().manual_seed(seed)
    return [(torch.randn(b, a, generator=g, dtype=torch.float64), torch.randn(b, generator=g, dtype=torch.float64))
            for a, b in zip(sizes[:-1], sizes[1:])]


def reference_assignments(layers, anchor, bias_in_cost=True):
    """Per hidden layer, the anchor neuron -> model neuron assignment, by hand: the cost is built
    with explicit loops, the previous assignment re-orders the incoming weights, and scipy's
    Hungarian solver finds the optimum."""
    out, prev = [], None
    for (w, b), (w0, b0) in list(zip(layers, anchor))[:-1]:
        w, b, w0, b0 = (x.numpy() for x in (w, b, w0, b0))
        if prev is not None:
            w = w[:, prev]  # the model's inputs in the anchor's order: input i of the anchor is model neuron prev[i]
        n, m = w0.shape[0], w.shape[0]
        cost = np.zeros((n, m))
        for i in range(n):
            for j in range(m):
                cost[i, j] = sum((w0[i, k] - w[j, k]) ** 2 for k in range(w.shape[1]))
                if bias_in_cost:
                    cost[i, j] += (b0[i] - b[j]) ** 2
        rows, cols = linear_sum_assignment(cost)
        assert list(rows) == list(range(n))
        out.append(cols)
        prev = cols
    return out


@pytest.mark.parametrize("sizes, seed", [((5, 7, 2), 0), ((9, 16, 16, 3), 1), ((4, 6, 6, 6, 2), 2), ((3, 1, 2), 3)])
def test_the_maps_are_the_optimal_assignments_on_the_hand_built_cost(sizes, seed):
    anchor, model = random_layers(sizes, seed), random_layers(sizes, seed + 100)
    _, maps = align_layers(model, anchor)
    for t, cols in zip(maps, reference_assignments(model, anchor)):
        assert torch.equal(t.argmax(dim=1), torch.as_tensor(cols))
        assert torch.equal(t, torch.eye(t.shape[1], dtype=t.dtype)[cols])  # a permutation matrix exactly


def test_the_bias_decides_where_the_weights_alone_would_match_otherwise():
    # anchor: a1 = (w 0, b 0), a2 = (w 1, b 10); model: m1 = (w 0.4, b 10), m2 = (w 0.6, b 0).
    # Weights alone pair a1-m1 and a2-m2 (cost 0.16 + 0.16); with the bias a1-m2 and a2-m1 (0.36 + 0.36).
    anchor = [(torch.tensor([[0.0], [1.0]], dtype=torch.float64), torch.tensor([0.0, 10.0], dtype=torch.float64)),
              (torch.eye(2, dtype=torch.float64), torch.zeros(2, dtype=torch.float64))]
    model = [(torch.tensor([[0.4], [0.6]], dtype=torch.float64), torch.tensor([10.0, 0.0], dtype=torch.float64)),
             (torch.eye(2, dtype=torch.float64), torch.zeros(2, dtype=torch.float64))]
    assert [list(c) for c in reference_assignments(model, anchor)] == [[1, 0]]
    assert [list(c) for c in reference_assignments(model, anchor, bias_in_cost=False)] == [[0, 1]]
    _, with_bias = align_layers(model, anchor)
    _, without = align_layers(model, anchor, bias_in_cost=False)
    assert with_bias[0].argmax(dim=1).tolist() == [1, 0] and without[0].argmax(dim=1).tolist() == [0, 1]


def test_neurons_that_tie_on_weights_are_told_apart_by_their_bias():
    # two anchor neurons share their incoming weights and differ only in the bias; a permuted copy
    # aligns back exactly only if the bias is in the cost
    anchor = random_layers((4, 6, 2), 7)
    w, b = anchor[0]
    w[3] = w[1]
    b[3] = b[1] + 5.0
    perm = torch.tensor([3, 0, 5, 1, 4, 2])
    model = [(w[perm], b[perm]), (anchor[1][0][:, perm], anchor[1][1])]
    aligned, maps = align_layers(model, anchor)
    assert torch.equal(maps[0].argmax(dim=1), torch.argsort(perm))
    torch.testing.assert_close(aligned[0][1], b)
    torch.testing.assert_close(aligned[1][0], anchor[1][0])


def _net(draw_widths, seed):
    return random_layers(draw_widths, seed)


widths = st.lists(st.integers(1, 7), min_size=1, max_size=3)


@settings(deadline=None)
@given(hidden=widths, n_in=st.integers(1, 5), n_out=st.integers(1, 4), seed=st.integers(0, 10_000),
       perm_seed=st.integers(0, 10_000))
def test_a_permuted_copy_aligns_back_and_fuses_to_the_same_function(hidden, n_in, n_out, seed, perm_seed):
    sizes = [n_in, *hidden, n_out]
    net = random_layers(sizes, seed)
    g = torch.Generator().manual_seed(perm_seed)
    perms = [torch.randperm(h, generator=g) for h in hidden]
    copy, prev = [], None
    for k, (w, b) in enumerate(net):
        if prev is not None:
            w = w[:, prev]
        if k < len(hidden):
            w, b = w[perms[k]], b[perms[k]]
            prev = perms[k]
        copy.append((w, b))
    aligned, maps = align_layers(copy, net)
    for (wa, ba), (w, b) in zip(aligned, net):
        torch.testing.assert_close(wa, w)
        torch.testing.assert_close(ba, b)
    for t, p in zip(maps, perms):  # each map undoes its layer's permutation
        assert torch.equal(t.argmax(dim=1), torch.argsort(p))
    fused = fuse([net, copy], activation=torch.tanh)
    for (wf, bf), (w, b) in zip(fused, net):
        torch.testing.assert_close(wf, w)
        torch.testing.assert_close(bf, b)


@settings(deadline=None)
@given(hidden=widths, seed=st.integers(0, 10_000))
def test_alignment_is_function_preserving_and_its_maps_are_permutations(hidden, seed):
    sizes = [3, *hidden, 2]
    anchor, model = random_layers(sizes, seed), random_layers(sizes, seed + 1)
    aligned, maps = align_layers(model, anchor)
    x = torch.randn(5, 3, dtype=torch.float64, generator=torch.Generator().manual_seed(seed))

    def run(layers):
        h = x
        for k, (w, b) in enumerate(layers):
            h = h @ w.T + b
            if k < len(layers) - 1:
                h = torch.tanh(h)
        return h

    torch.testing.assert_close(run(aligned), run(model))
    for t in maps:
        assert torch.equal(t.sum(dim=0), torch.ones(t.shape[1], dtype=t.dtype))
        assert torch.equal(t.sum(dim=1), torch.ones(t.shape[0], dtype=t.dtype))
        assert set(t.unique().tolist()) <= {0.0, 1.0}
    assert neurons_moved(align_layers(anchor, anchor)[1]) == [0] * len(hidden)


@settings(deadline=None)
@given(n=st.integers(1, 8), d=st.integers(1, 6), seed=st.integers(0, 10_000))
def test_the_transport_map_is_the_hungarian_optimum(n, d, seed):
    g = torch.Generator().manual_seed(seed)
    a, m = torch.randn(n, d, generator=g, dtype=torch.float64), torch.randn(n, d, generator=g, dtype=torch.float64)
    cost = ((a[:, None, :] - m[None, :, :]) ** 2).sum(-1).numpy()
    rows, cols = linear_sum_assignment(cost)
    t = transport_map(a, m)
    chosen = t.argmax(dim=1).numpy()
    # the same optimal cost (the optimum may be reached by two assignments only on ties)
    assert np.isclose(cost[np.arange(n), chosen].sum(), cost[rows, cols].sum())


def test_the_transport_map_is_the_row_normalised_coupling_for_any_solver_and_width():
    from renaissance.fusion.transport import coupling

    g = torch.Generator().manual_seed(5)
    a, m = torch.randn(3, 4, generator=g, dtype=torch.float64), torch.randn(5, 4, generator=g, dtype=torch.float64)
    for solver, reg in (("emd", 0.05), ("sinkhorn", 0.05), ("sinkhorn", 0.5)):
        plan = coupling(a, m, solver=solver, sinkhorn_reg=reg)
        t = transport_map(a, m, solver=solver, sinkhorn_reg=reg)
        torch.testing.assert_close(t, plan / plan.sum(dim=1, keepdim=True))
        torch.testing.assert_close(t.sum(dim=1), torch.ones(3, dtype=t.dtype))
    square = torch.randn(4, 4, generator=g, dtype=torch.float64), torch.randn(4, 4, generator=g, dtype=torch.float64)
    default = transport_map(*square, solver="sinkhorn")
    torch.testing.assert_close(default, transport_map(*square, solver="sinkhorn", sinkhorn_reg=0.05))
    assert not torch.allclose(default, transport_map(*square, solver="sinkhorn", sinkhorn_reg=0.5))
    plan = coupling(*square, solver="sinkhorn")
    torch.testing.assert_close(default, plan / plan.sum(dim=1, keepdim=True))  # each row by its own sum


def test_neurons_moved_counts_anchor_neurons_for_unequal_widths_too():
    t = torch.tensor([[0.0, 0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.5, 0.0]])
    assert neurons_moved([t]) == [2]  # anchor neuron 0 takes model neuron 2, 1 keeps 1, 2 takes 0 (the first of a tie)

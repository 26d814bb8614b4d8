"""The fusion contract: exact invariances, determinism and clear errors."""
import copy

import pytest
import torch
from torch import nn

from renaissance.fusion.layers import linear_layers
from renaissance.fusion.transport import align, align_layers, fuse, neurons_moved, transport_map


def mlp(sizes, seed, act=nn.ReLU):
    torch.manual_seed(seed)
    mods = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        mods.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            mods.append(act())
    return nn.Sequential(*mods)


def permuted_copy(net, seed=123):
    """Same function as ``net`` with every hidden layer's neurons shuffled."""
    g = torch.Generator().manual_seed(seed)
    out = copy.deepcopy(net)
    linears = [m for m in out if isinstance(m, nn.Linear)]
    with torch.no_grad():
        for cur, nxt in zip(linears[:-1], linears[1:]):
            perm = torch.randperm(cur.out_features, generator=g)
            cur.weight.copy_(cur.weight[perm])
            cur.bias.copy_(cur.bias[perm])
            nxt.weight.copy_(nxt.weight[:, perm])
    return out


def params(net):
    return torch.cat([p.detach().flatten() for p in net.parameters()])


@pytest.mark.parametrize("sizes", [(784, 32, 2), (9, 64, 64, 2), (22, 64, 64, 6)])
def test_align_recovers_permuted_copy(sizes):
    net = mlp(sizes, seed=0, act=nn.Tanh)
    shuffled = permuted_copy(net)
    assert not torch.allclose(params(shuffled), params(net))
    aligned = align(shuffled, to=net)
    torch.testing.assert_close(params(aligned), params(net))
    x = torch.randn(16, sizes[0])
    torch.testing.assert_close(aligned(x), net(x))



def test_neurons_moved_counts_what_the_alignment_displaces_and_zero_means_naive_averaging():
    net = mlp((9, 16, 16, 2), seed=0, act=nn.Tanh)
    layers = linear_layers(net)
    w0, b0 = layers[0]
    swap = torch.arange(16)
    swap[[3, 5, 11]] = torch.tensor([5, 11, 3])  # a 3-cycle in the first hidden layer, the second untouched
    twin = [(w0[swap], b0[swap]), (layers[1][0][:, swap], layers[1][1]), layers[2]]
    _, maps = align_layers(twin, layers)
    assert neurons_moved(maps) == [3, 0]
    _, same = align_layers(layers, layers)
    assert neurons_moved(same) == [0, 0]
    for a, b in zip(linear_layers(fuse([net, net])), linear_layers(fuse([net, net], method="average"))):
        assert torch.equal(a[0], b[0]) and torch.equal(a[1], b[1])

def test_align_preserves_function_of_unrelated_model():
    net, other = mlp((10, 16, 16, 3), 0), mlp((10, 16, 16, 3), 1)
    aligned = align(other, to=net)
    x = torch.randn(32, 10)
    torch.testing.assert_close(aligned(x), other(x), rtol=1e-5, atol=1e-5)
    # it is a re-indexing: same multiset of first-layer rows
    torch.testing.assert_close(aligned[0].weight.sum(0), other[0].weight.sum(0), rtol=1e-5, atol=1e-5)


def test_fuse_ot_with_permuted_copy_is_the_same_function_average_is_not():
    net = mlp((9, 64, 64, 2), 0)
    shuffled = permuted_copy(net)
    x = torch.randn(64, 9)
    fused = fuse([net, shuffled], method="ot")
    torch.testing.assert_close(fused(x), net(x))
    naive = fuse([net, shuffled], method="average")
    assert (naive(x) - net(x)).abs().max() > 1e-2


def test_fuse_of_identical_models_is_the_model():
    net = mlp((12, 8, 8, 4), 3)
    for method in ("ot", "average"):
        torch.testing.assert_close(params(fuse([net, net], method=method)), params(net))


def test_three_parents_and_weights():
    net = mlp((9, 64, 64, 2), 0)
    a, b = permuted_copy(net, 1), permuted_copy(net, 2)
    x = torch.randn(8, 9)
    torch.testing.assert_close(fuse([net, a, b], method="ot")(x), net(x))
    torch.testing.assert_close(fuse([net, a, b], method="ot", weights=[0.5, 0.25, 0.25])(x), net(x))
    # weights really weight: all mass on the second parent reproduces its aligned self
    other = mlp((9, 64, 64, 2), 7)
    only_second = fuse([net, other, a], method="ot", weights=[0.0, 1.0, 0.0])
    torch.testing.assert_close(params(only_second), params(align(other, to=net)))
    naive = fuse([net, other], method="average", weights=[0.25, 0.75])
    torch.testing.assert_close(params(naive), 0.25 * params(net) + 0.75 * params(other))


def test_fusion_is_deterministic():
    a, b = mlp((20, 32, 32, 3), 0), mlp((20, 32, 32, 3), 1)
    first = params(fuse([a, b], method="ot"))
    for _ in range(3):
        assert torch.equal(params(fuse([a, b], method="ot")), first)


def test_fuse_returns_new_model_and_leaves_inputs_untouched():
    a, b = mlp((5, 4, 2), 0), mlp((5, 4, 2), 1)
    before = params(a).clone(), params(b).clone()
    fused = fuse([a, b])
    assert fused is not a and isinstance(fused, nn.Sequential)
    assert torch.equal(params(a), before[0]) and torch.equal(params(b), before[1])


def test_list_of_weight_bias_pairs():
    net = mlp((9, 16, 16, 2), 0)
    pairs = [(m.weight.detach(), m.bias.detach()) for m in net if isinstance(m, nn.Linear)]
    shuffled = [(m.weight.detach(), m.bias.detach()) for m in permuted_copy(net) if isinstance(m, nn.Linear)]
    aligned = align(shuffled, to=pairs)
    assert isinstance(aligned, list)
    for (w, b), (w0, b0) in zip(aligned, pairs):
        torch.testing.assert_close(w, w0)
        torch.testing.assert_close(b, b0)
    fused = fuse([pairs, shuffled])
    torch.testing.assert_close(fused[0][0], pairs[0][0])


def test_emd_map_is_a_permutation_sinkhorn_map_is_row_stochastic():
    x = torch.randn(12, 5)
    t = transport_map(x, x[torch.randperm(12)])
    assert set(t.unique().tolist()) == {0.0, 1.0}
    assert torch.equal(t.sum(0), torch.ones(12)) and torch.equal(t.sum(1), torch.ones(12))
    soft = transport_map(x, x, solver="sinkhorn", sinkhorn_reg=0.5)
    torch.testing.assert_close(soft.sum(1), torch.ones(12, dtype=torch.float64))
    assert (soft > 0).sum() > 12  # genuinely soft


def test_sinkhorn_option_approaches_exact_alignment_when_sharp():
    net = mlp((9, 16, 16, 2), 0)
    fused = fuse([net, permuted_copy(net)], method="ot", solver="sinkhorn", sinkhorn_reg=1e-3)
    x = torch.randn(8, 9)
    torch.testing.assert_close(fused(x), net(x), rtol=1e-3, atol=1e-3)


# ---------------------------------------------------------------------------- errors

def test_error_fewer_than_two_models():
    with pytest.raises(ValueError, match="at least two models"):
        fuse([mlp((4, 3, 2), 0)])


def test_error_different_depths():
    with pytest.raises(ValueError, match="different depths"):
        fuse([mlp((4, 3, 2), 0), mlp((4, 3, 3, 2), 0)])


def test_error_different_layer_sizes_names_the_layer():
    with pytest.raises(ValueError, match=r"layer 0.*different layer sizes"):
        fuse([mlp((4, 3, 2), 0), mlp((4, 5, 2), 0)], method="average")


def test_error_different_input_and_output_sizes():
    with pytest.raises(ValueError, match="different input sizes"):
        fuse([mlp((4, 3, 2), 0), mlp((5, 3, 2), 0)])
    with pytest.raises(ValueError, match="different output sizes"):
        align(mlp((4, 3, 2), 0), to=mlp((4, 3, 3), 0))


def test_error_unalignable_layer_type():
    bad = nn.Sequential(nn.Linear(4, 3), nn.BatchNorm1d(3), nn.Linear(3, 2))
    with pytest.raises(ValueError, match=r"module 1 \(BatchNorm1d\) cannot be aligned"):
        fuse([bad, bad])
    softmax_inside = nn.Sequential(nn.Linear(4, 3), nn.Softmax(dim=-1), nn.Linear(3, 2))
    with pytest.raises(ValueError, match="Softmax"):
        fuse([softmax_inside, softmax_inside])
    fine = nn.Sequential(nn.Linear(4, 3), nn.ReLU(), nn.Linear(3, 2), nn.Softmax(dim=-1))
    fuse([fine, fine])


def test_error_non_finite_weights_names_the_layer():
    a, b = mlp((4, 3, 3, 2), 0), mlp((4, 3, 3, 2), 1)
    with torch.no_grad():
        b[2].weight[0, 0] = float("nan")
    with pytest.raises(ValueError, match=r"model 1: layer 1 weight contains NaN"):
        fuse([a, b])
    with torch.no_grad():
        b[2].weight[0, 0] = 0.0
        b[0].bias[1] = float("inf")
    with pytest.raises(ValueError, match=r"layer 0 bias contains NaN or infinite"):
        fuse([a, b])


@pytest.mark.parametrize(
    "weights, message",
    [([0.5], "one entry per model"), ([1.5, -0.5], "non-negative"), ([0.5, 0.6], "sum to 1")],
)
def test_error_bad_fusion_weights(weights, message):
    with pytest.raises(ValueError, match=message):
        fuse([mlp((4, 3, 2), 0), mlp((4, 3, 2), 1)], weights=weights)


def test_error_unknown_method_and_solver():
    nets = [mlp((4, 3, 2), 0), mlp((4, 3, 2), 1)]
    with pytest.raises(ValueError, match="unknown method"):
        fuse(nets, method="mean")
    with pytest.raises(ValueError, match="unknown solver"):
        fuse(nets, solver="hungarian")


def test_error_malformed_pairs():
    with pytest.raises(ValueError, match="layer 1 expects 4 inputs but layer 0 has 3 outputs"):
        linear_layers([(torch.zeros(3, 2), torch.zeros(3)), (torch.zeros(2, 4), torch.zeros(2))])
    with pytest.raises(ValueError, match="bias has shape"):
        linear_layers([(torch.zeros(3, 2), torch.zeros(2))])


def test_unequal_widths_fuse_into_the_first_models_widths():
    from renaissance.fusion.transport import coupling

    torch.manual_seed(0)
    narrow = nn.Sequential(nn.Linear(5, 4), nn.Tanh(), nn.Linear(4, 3), nn.Tanh(), nn.Linear(3, 2))
    wide = nn.Sequential(nn.Linear(5, 8), nn.Tanh(), nn.Linear(8, 6), nn.Tanh(), nn.Linear(6, 2))
    fused = fuse([narrow, wide], method="ot")
    assert [m.weight.shape for m in fused if isinstance(m, nn.Linear)] == [(4, 5), (3, 4), (2, 3)]
    x = torch.randn(7, 5)
    assert torch.isfinite(fused(x)).all() and fused(x).shape == (7, 2)
    # the coupling's marginals: every anchor neuron gets 1/4 of the mass, every wide neuron gives 1/8
    plan = coupling(narrow[0].weight.detach(), wide[0].weight.detach())
    assert plan.shape == (4, 8)
    torch.testing.assert_close(plan.sum(1), torch.full((4,), 1 / 4, dtype=torch.float64))
    torch.testing.assert_close(plan.sum(0), torch.full((8,), 1 / 8, dtype=torch.float64))
    # the other way round the result takes the wide model's widths
    assert [m.weight.shape for m in fuse([wide, narrow]) if isinstance(m, nn.Linear)] == [(8, 5), (6, 8), (2, 6)]


def test_a_wide_copy_of_a_narrow_model_aligns_back_to_it():
    """Each narrow neuron duplicated: the wide model computes the same function with every
    neuron's outgoing weights halved, and aligning it onto the narrow one recovers the narrow one."""
    torch.manual_seed(1)
    narrow = nn.Sequential(nn.Linear(5, 4), nn.Tanh(), nn.Linear(4, 2))
    w1, b1, w2, b2 = (p.detach() for p in (narrow[0].weight, narrow[0].bias, narrow[2].weight, narrow[2].bias))
    perm = torch.randperm(8)
    wide_layers = [(torch.cat([w1, w1])[perm], torch.cat([b1, b1])[perm]), (torch.cat([w2, w2], 1)[:, perm] / 2, b2)]
    x = torch.randn(9, 5)
    wide_out = torch.tanh(x @ wide_layers[0][0].T + wide_layers[0][1]) @ wide_layers[1][0].T + wide_layers[1][1]
    torch.testing.assert_close(wide_out, narrow(x))
    aligned = align(wide_layers, to=narrow)
    torch.testing.assert_close(aligned(x), narrow(x))


def test_unequal_widths_are_an_error_for_naive_averaging_and_depths_must_match():
    a = nn.Sequential(nn.Linear(5, 4), nn.Tanh(), nn.Linear(4, 2))
    b = nn.Sequential(nn.Linear(5, 8), nn.Tanh(), nn.Linear(8, 2))
    with pytest.raises(ValueError, match="only method='ot' fuses unequal widths"):
        fuse([a, b], method="average")
    deep = nn.Sequential(nn.Linear(5, 4), nn.Tanh(), nn.Linear(4, 4), nn.Tanh(), nn.Linear(4, 2))
    with pytest.raises(ValueError, match="different depths"):
        fuse([a, deep])


# --- one-shot options: activation matching and the REPAIR-style correction ----------------------

X = torch.randn(256, 6, generator=torch.Generator().manual_seed(5))


def test_activation_matching_recovers_a_permuted_copy_exactly():
    net = mlp((6, 16, 12, 3), 0, act=nn.Tanh)
    fused = fuse([net, permuted_copy(net)], match="activations", inputs=X)
    torch.testing.assert_close(fused(X), net(X))


def test_correction_restores_each_neurons_statistics_to_the_parents_average():
    from renaissance.fusion.layers import linear_layers
    from renaissance.fusion.transport import activations_of, align, hidden_activations

    a, b = mlp((6, 16, 12, 3), 2, act=nn.Tanh), mlp((6, 16, 12, 3), 3, act=nn.Tanh)
    fused = fuse([a, b], inputs=X, correct=True)
    acts = activations_of(a)
    parents = [linear_layers(a), linear_layers(align(b, to=a))]
    got = hidden_activations(linear_layers(fused), acts, X)
    for k in range(2):
        pres = [hidden_activations(p, acts, X)[k][0] for p in parents]
        torch.testing.assert_close(got[k][0].mean(0), (pres[0].mean(0) + pres[1].mean(0)) / 2, atol=1e-5, rtol=1e-4)
        torch.testing.assert_close(got[k][0].std(0), (pres[0].std(0) + pres[1].std(0)) / 2, atol=1e-5, rtol=1e-4)
    plain = fuse([a, b])
    assert not torch.allclose(plain(X), fused(X))
    # a permuted copy needs no correction: the function is kept
    torch.testing.assert_close(fuse([a, permuted_copy(a)], inputs=X, correct=True)(X), a(X), atol=1e-5, rtol=1e-4)


def test_one_shot_options_need_inputs_and_an_activation():
    a, b = mlp((6, 8, 3), 0), mlp((6, 8, 3), 1)
    with pytest.raises(ValueError, match="need inputs="):
        fuse([a, b], match="activations")
    with pytest.raises(ValueError, match=r"inputs must have shape \(N >= 2, 6\), got \(10, 5\)"):
        fuse([a, b], correct=True, inputs=torch.randn(10, 5))
    pairs = [(m.weight.detach(), m.bias.detach()) for m in a if isinstance(m, nn.Linear)]
    with pytest.raises(ValueError, match="needs activation="):
        fuse([pairs, pairs], correct=True, inputs=X)
    fuse([pairs, pairs], correct=True, inputs=X, activation=torch.relu)
    with pytest.raises(ValueError, match="unknown match 'gradients'"):
        fuse([a, b], match="gradients", inputs=X)

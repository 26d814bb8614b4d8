"""The fusion options beyond the paper's default path, each against a reference built here: Sinkhorn
(the cost scaled by its mean), the paper author's alignment (``align_output``, ``bias_in_cost``,
``reorder="notebook"``), activation matching and the REPAIR correction, models without biases, the
dtype a user gets back, and every refusal's exact message."""
import re

import numpy as np
import ot
import pytest
import torch
from torch import nn

from renaissance.fusion.transport import (activations_of, align, align_layers, coupling, fuse, hidden_activations,
                                          repair)


def exactly(message: str) -> str:
    """``pytest.raises(match=...)`` for this message and nothing around it."""
    return f"^{re.escape(message)}$"


def layers_of(sizes, seed, bias=True, scale=1.0):
    g = torch.Generator().manual_seed(seed)
    return [(scale * torch.randn(b, a, generator=g, dtype=torch.float64),
             scale * torch.randn(b, generator=g, dtype=torch.float64) if bias else None)
            for a, b in zip(sizes[:-1], sizes[1:])]


def permuted(layers, perms):
    """``layers`` with hidden layer k's neurons in the order ``perms[k]`` (the same function)."""
    out, prev = [], None
    for k, (w, b) in enumerate(layers):
        if prev is not None:
            w = w[:, prev]
        if k < len(perms):
            w, b = w[perms[k]], None if b is None else b[perms[k]]
            prev = perms[k]
        out.append((w, b))
    return out


def forward(layers, x, act=torch.tanh):
    for k, (w, b) in enumerate(layers):
        x = x @ w.T + (0 if b is None else b)
        x = act(x) if k < len(layers) - 1 else x
    return x


def sequential(layers, bias=True):
    mods = []
    for k, (w, b) in enumerate(layers):
        lin = nn.Linear(w.shape[1], w.shape[0], bias=bias)
        with torch.no_grad():
            lin.weight.copy_(w)
            if bias:
                lin.bias.copy_(b)
        mods += [lin] + ([nn.Tanh()] if k < len(layers) - 1 else [])
    return nn.Sequential(*mods)


CYCLE = [torch.tensor([1, 2, 3, 0]), torch.tensor([2, 0, 3, 1])]  # not their own inverses


# --- Sinkhorn -------------------------------------------------------------------------------

@pytest.mark.parametrize("scale", [0.1, 3.0])  # a mean cost below 1 and above it
def test_sinkhorn_solves_the_cost_divided_by_its_mean(scale):
    a, m = (scale * torch.randn(5, 3, generator=torch.Generator().manual_seed(s), dtype=torch.float64) for s in (0, 1))
    cost = ot.dist(a.numpy(), m.numpy())
    expected = ot.sinkhorn(np.full(5, 0.2), np.full(5, 0.2), cost / cost.mean(), 0.3)
    assert torch.allclose(coupling(a, m, solver="sinkhorn", sinkhorn_reg=0.3), torch.from_numpy(expected), atol=1e-12)


def test_sinkhorn_between_identical_neurons_is_uniform_and_finite():
    same = torch.ones(3, 2, dtype=torch.float64)  # every cost 0: nothing to divide by
    assert torch.allclose(coupling(same, same, solver="sinkhorn"), torch.full((3, 3), 1 / 9, dtype=torch.float64))


@pytest.mark.parametrize("reg", [0, -0.1])
def test_sinkhorn_needs_a_positive_regularisation(reg):
    a = torch.randn(3, 2, dtype=torch.float64)
    with pytest.raises(ValueError, match=exactly(f"sinkhorn_reg must be positive, got {reg}")):
        coupling(a, a, solver="sinkhorn", sinkhorn_reg=reg)


def test_sinkhorns_default_regularisation_is_0_05_at_every_entry_point():
    model, anchor = layers_of([3, 6, 2], 0), layers_of([3, 6, 2], 1)
    for call in (lambda **kw: align_layers(model, anchor, solver="sinkhorn", **kw)[0],
                 lambda **kw: align(model, anchor, solver="sinkhorn", **kw),
                 lambda **kw: fuse([anchor, model], solver="sinkhorn", **kw)):
        default, explicit, other = call(), call(sinkhorn_reg=0.05), call(sinkhorn_reg=1.05)
        assert all(torch.equal(w, v) for (w, _), (v, _) in zip(default, explicit))
        assert not all(torch.allclose(w, v) for (w, _), (v, _) in zip(default, other))


def test_align_passes_the_solver_and_its_regularisation_on():
    model, anchor = layers_of([3, 5, 2], 2), layers_of([3, 5, 2], 3)
    expected, _ = align_layers(model, anchor, solver="sinkhorn", sinkhorn_reg=0.5)
    found = align(model, anchor, solver="sinkhorn", sinkhorn_reg=0.5)
    assert all(torch.equal(w, v) and torch.equal(b, c) for (w, b), (v, c) in zip(found, expected))


# --- the paper author's alignment -------------------------------------------------------------

def test_notebook_reorder_reorders_by_the_inverse_map():
    """With a 3-cycle (not its own inverse) the notebook's bookkeeping re-orders the next layer's
    inputs by the inverse permutation: the hand-built result below, not the model's function."""
    anchor = layers_of([3, 4, 4, 2], 4)
    model = permuted(anchor, CYCLE)
    aligned, maps = align_layers(model, anchor, reorder="notebook")
    assert torch.equal(aligned[0][0], anchor[0][0])  # the first layer has no previous map
    p0 = maps[0]  # anchor neuron i <- the model neuron that holds it: a permutation matrix
    assert torch.equal(p0.argmax(1), torch.argsort(CYCLE[0]))
    w1 = model[1][0] @ p0  # the notebook's W @ T (the map's order would be W @ T.T)
    assert torch.allclose(aligned[1][0], maps[1] @ w1)
    x = torch.randn(7, 3, dtype=torch.float64)
    assert not torch.allclose(forward(aligned, x), forward(model, x))
    mapped, _ = align_layers(model, anchor)  # the default re-order keeps the function: the anchor itself here
    assert all(torch.allclose(w, v) for (w, _), (v, _) in zip(mapped, anchor))


def test_fuse_passes_the_notebook_reorder_on():
    anchor = layers_of([3, 4, 4, 2], 5)
    fused = fuse([anchor, permuted(anchor, CYCLE)], reorder="notebook")
    x = torch.randn(7, 3, dtype=torch.float64)
    assert not torch.allclose(forward(fused, x), forward(anchor, x))
    assert torch.allclose(forward(fuse([anchor, permuted(anchor, CYCLE)]), x), forward(anchor, x))


def test_notebook_reorder_needs_exact_emd_and_equal_widths():
    message = "reorder='notebook' needs exact EMD between layers of equal widths (a permutation)"
    with pytest.raises(ValueError, match=exactly(message)):
        align_layers(layers_of([3, 4, 2], 0), layers_of([3, 4, 2], 1), solver="sinkhorn", reorder="notebook")
    with pytest.raises(ValueError, match=exactly(message)):
        align_layers(layers_of([3, 6, 2], 0), layers_of([3, 4, 2], 1), reorder="notebook")
    with pytest.raises(ValueError, match=exactly("unknown reorder 'inverse': expected 'map' or 'notebook'")):
        align_layers(layers_of([3, 4, 2], 0), layers_of([3, 4, 2], 1), reorder="inverse")


def test_align_output_permutes_the_output_neurons_too():
    anchor = layers_of([3, 4, 3], 6)
    model = permuted(anchor, [CYCLE[0], torch.tensor([2, 0, 1])])  # the outputs swapped as well
    aligned, maps = align_layers(model, anchor, align_output=True)
    assert len(maps) == 2 and torch.equal(maps[1].argmax(1), torch.argsort(torch.tensor([2, 0, 1])))
    assert all(torch.allclose(w, v) and torch.allclose(b, c) for (w, b), (v, c) in zip(aligned, anchor))
    fused = fuse([anchor, model], align_output=True)
    assert all(torch.allclose(w, v) and torch.allclose(b, c) for (w, b), (v, c) in zip(fused, anchor))
    kept = fuse([anchor, model])  # by default output neurons keep their meaning: a swap is averaged in
    assert not torch.allclose(kept[1][1], anchor[1][1])


def test_without_the_bias_in_the_cost_neurons_are_matched_on_weights_alone():
    """Two hidden neurons that the weights pair one way and the bias the other."""
    out = torch.ones(1, 2, dtype=torch.float64)
    anchor = [(torch.tensor([[1.0], [1.1]], dtype=torch.float64), torch.tensor([10.0, -10.0], dtype=torch.float64)),
              (out, torch.zeros(1, dtype=torch.float64))]
    model = [(torch.tensor([[1.0], [1.1]], dtype=torch.float64), torch.tensor([-10.0, 10.0], dtype=torch.float64)),
             (out, torch.zeros(1, dtype=torch.float64))]
    by_weights = fuse([anchor, model], bias_in_cost=False)
    assert torch.allclose(by_weights[0][1], torch.zeros(2, dtype=torch.float64))  # 10 with -10: weights paired
    with_bias = fuse([anchor, model])
    assert torch.allclose(with_bias[0][1], torch.tensor([10.0, -10.0], dtype=torch.float64))  # bias paired


# --- activation matching and REPAIR -------------------------------------------------------------

def dead_input_pair():
    """A model and a permuted copy whose large weights on input 2 (always 0 in ``inputs``) stay in
    the anchor's order, so weight matching pairs the wrong neurons; their activations on
    ``inputs`` pair the right ones."""
    anchor = layers_of([3, 4, 2], 7, scale=0.3)
    anchor[0][0][:, 2] = torch.tensor([0.0, 10.0, 20.0, 30.0], dtype=torch.float64)
    model = permuted(anchor, [CYCLE[0]])
    w, b = model[0]
    w = w.clone()
    w[:, 2] = anchor[0][0][:, 2]
    inputs = torch.randn(64, 3, generator=torch.Generator().manual_seed(8), dtype=torch.float64)
    inputs[:, 2] = 0
    return anchor, [(w, b), model[1]], inputs


def test_activation_matching_pairs_neurons_by_what_they_compute():
    anchor, model, inputs = dead_input_pair()
    on_inputs = fuse([anchor, model], match="activations", inputs=inputs, activation=torch.tanh)
    assert torch.allclose(forward(on_inputs, inputs), forward(anchor, inputs))
    on_weights = fuse([anchor, model])
    assert not torch.allclose(forward(on_weights, inputs), forward(anchor, inputs), atol=1e-3)


def test_activations_of_a_sequential_are_the_modules_between_its_linears():
    acts = activations_of(nn.Sequential(nn.Linear(2, 3), nn.Tanh(), nn.Linear(3, 3), nn.ReLU(), nn.Linear(3, 1)))
    x = torch.linspace(-2, 2, 9)
    assert len(acts) == 2 and torch.equal(acts[0](x), torch.tanh(x)) and torch.equal(acts[1](x), torch.relu(x))
    assert len(activations_of(layers_of([2, 3, 3, 1], 0), torch.tanh)) == 2  # one per hidden layer
    with pytest.raises(ValueError, match=exactly("a model given as (weight, bias) pairs needs activation= "
                                                 "(e.g. torch.tanh) to be run")):
        activations_of(layers_of([2, 3, 1], 0))


def test_hidden_activations_are_the_forward_pass_with_or_without_biases():
    x = torch.randn(5, 3, dtype=torch.float64)
    for bias in (True, False):
        layers = layers_of([3, 4, 4, 2], 9, bias=bias)
        found = hidden_activations(layers, [torch.tanh] * 2, x)
        pre0 = x @ layers[0][0].T + (layers[0][1] if bias else 0)
        pre1 = torch.tanh(pre0) @ layers[1][0].T + (layers[1][1] if bias else 0)
        assert torch.allclose(found[0][0], pre0) and torch.allclose(found[1][0], pre1)
        assert torch.allclose(found[1][1], torch.tanh(pre1))


def parents_and_inputs(bias=True):
    parents = [layers_of([3, 5, 4, 2], s, bias=bias) for s in (10, 11)]
    inputs = torch.randn(200, 3, generator=torch.Generator().manual_seed(12), dtype=torch.float64)
    return parents, inputs


@pytest.mark.parametrize("bias", [True, False])
def test_repair_restores_the_parents_average_std_and_with_a_bias_their_mean(bias):
    parents, inputs = parents_and_inputs(bias)
    weights = np.array([0.3, 0.7])
    averaged = fuse(parents, method="average", weights=weights)
    fixed = repair(averaged, parents, weights, [torch.tanh] * 2, inputs)
    targets = [hidden_activations(p, [torch.tanh] * 2, inputs) for p in parents]
    for k, (pre, _) in enumerate(hidden_activations(fixed, [torch.tanh] * 2, inputs)):
        std = sum(wi * t[k][0].std(0) for wi, t in zip(weights, targets))
        assert torch.allclose(pre.std(0), std)
        if bias:
            assert torch.allclose(pre.mean(0), sum(wi * t[k][0].mean(0) for wi, t in zip(weights, targets)))
        else:
            assert fixed[k][1] is None
    assert torch.equal(fixed[-1][0], averaged[-1][0])  # the output layer is not corrected


def test_repair_leaves_a_neuron_that_barely_varies_unscaled_and_sets_its_mean():
    """A pre-activation std below ``eps`` (1e-8) is noise: scaling it up to the parents' std would
    blow its tiny weights up; it keeps them and only its mean moves."""
    parents, inputs = parents_and_inputs()
    averaged = fuse(parents, method="average")
    averaged[0] = (averaged[0][0].clone(), averaged[0][1].clone())
    averaged[0][0][1] = 1e-12  # neuron 1 of the first layer all but ignores its inputs
    fixed = repair(averaged, parents, np.array([0.5, 0.5]), [torch.tanh] * 2, inputs)
    assert torch.equal(fixed[0][0][1], averaged[0][0][1])
    target = sum(0.5 * (inputs @ p[0][0].T + p[0][1])[:, 1].mean() for p in parents)
    assert torch.isclose(fixed[0][1][1], target)
    assert torch.all(fixed[0][0][[0, 2, 3, 4]].abs().sum(1) > 0)


def test_repair_and_fuse_return_the_models_dtype():
    parents = [[(w.float(), b.float()) for w, b in p] for p in parents_and_inputs()[0]]
    inputs = parents_and_inputs()[1].float()
    for fused in (fuse(parents), fuse(parents, correct=True, inputs=inputs, activation=torch.tanh),
                  fuse(parents, match="activations", inputs=inputs, activation=torch.tanh)):
        assert all(w.dtype == torch.float32 and b.dtype == torch.float32 for w, b in fused)


def test_two_inputs_are_enough_and_one_is_refused():
    parents, inputs = parents_and_inputs()
    fuse(parents, correct=True, inputs=inputs[:2], activation=torch.tanh)
    with pytest.raises(ValueError, match=exactly("inputs must have shape (N >= 2, 3), got (1, 3)")):
        fuse(parents, correct=True, inputs=inputs[:1], activation=torch.tanh)


def test_inputs_refusals_name_the_problem():
    parents, inputs = parents_and_inputs()
    with pytest.raises(ValueError, match=exactly("match='activations' and correct=True need inputs= "
                                                 "(a batch of the model's inputs)")):
        fuse(parents, correct=True, activation=torch.tanh)
    bad = inputs.clone()
    bad[0, 0] = float("nan")
    with pytest.raises(ValueError, match=exactly("inputs contain NaN or infinite values")):
        fuse(parents, match="activations", inputs=bad, activation=torch.tanh)


def test_models_fused_on_inputs_must_share_their_activations():
    tanh = sequential(layers_of([3, 4, 2], 0))
    relu = sequential(layers_of([3, 4, 2], 1))
    relu[1] = nn.ReLU()
    x = torch.randn(8, 3)
    with pytest.raises(ValueError, match=exactly("model 1's activations differ from model 0's: models fused on "
                                                 "inputs must share them")):
        fuse([tanh, relu], match="activations", inputs=x)
    fuse([tanh, relu])  # on weights alone activations play no part


# --- models without biases ----------------------------------------------------------------------

def test_models_without_biases_align_and_fuse_to_models_without_biases():
    anchor = layers_of([3, 4, 4, 2], 13, bias=False)
    model = permuted(anchor, CYCLE)
    x = torch.randn(6, 3, dtype=torch.float64)
    aligned = align(model, anchor)
    assert all(b is None for _, b in aligned) and torch.allclose(forward(aligned, x), forward(model, x))
    fused = fuse([anchor, model])
    assert all(b is None for _, b in fused) and torch.allclose(forward(fused, x), forward(anchor, x))
    net = fuse([sequential(anchor, bias=False), sequential(model, bias=False)])
    assert isinstance(net, nn.Sequential) and torch.allclose(net(x.float()).double(), forward(anchor, x), atol=1e-5)


# --- what align returns, and the refusals ----------------------------------------------------------

def test_align_returns_the_models_type_and_the_anchors_when_widths_differ():
    anchor = sequential(layers_of([3, 4, 2], 14))
    pairs = permuted(layers_of([3, 4, 2], 14), [CYCLE[0]])
    assert isinstance(align(pairs, anchor), list)
    assert isinstance(align(layers_of([3, 6, 2], 15), anchor), nn.Sequential)  # the anchor's widths and modules


def test_align_names_the_argument_at_fault():
    good = layers_of([3, 4, 2], 0)
    with pytest.raises(ValueError, match=exactly("model: has no layers")):
        align([], good)
    with pytest.raises(ValueError, match=exactly("anchor: has no layers")):
        align(good, [])
    with pytest.raises(ValueError, match=exactly("model takes 5 inputs but anchor takes 3 (different input sizes)")):
        align(layers_of([5, 4, 2], 0), good)


def test_fuse_needs_a_sequence_of_models():
    models = [layers_of([3, 4, 2], s) for s in (0, 1)]
    for given in (iter(models), models[:1], sequential(models[0])):
        with pytest.raises(ValueError, match=exactly("fuse needs a sequence of at least two models")):
            fuse(given)


def test_weights_are_finite_and_sum_to_one_within_1e_6():
    models = [layers_of([3, 4, 2], s) for s in (0, 1)]
    with pytest.raises(ValueError, match=exactly("weights must be finite, got [nan, 0.5]")):
        fuse(models, weights=[float("nan"), 0.5])
    fuse(models, weights=[0.5, 0.5 + 9e-7])
    with pytest.raises(ValueError, match=exactly("weights must sum to 1, got sum 1")):
        fuse(models, weights=[0.5, 0.5 + 2e-6])


def test_between_equal_widths_the_next_layer_is_reordered_by_the_row_normalised_map():
    """Sinkhorn's rows meet their marginals exactly, its columns only within its tolerance: the
    map ``T`` (rows summing to 1) re-orders the next layer's inputs, as for exact EMD."""
    model, anchor = layers_of([3, 5, 5, 2], 16), layers_of([3, 5, 5, 2], 17)
    aligned, maps = align_layers(model, anchor, solver="sinkhorn", sinkhorn_reg=0.05)
    assert torch.allclose(aligned[1][0], maps[1] @ (model[1][0] @ maps[0].T), rtol=0, atol=1e-12)

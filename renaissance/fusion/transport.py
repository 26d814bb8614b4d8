"""Optimal-transport fusion of MLPs (the paper's "Neural Matching and Weights Fusion").

Pure tensor math: this module knows nothing of RL or stable-baselines3.

A model is either a ``torch.nn.Sequential`` of ``nn.Linear`` layers separated by
elementwise activations, or a plain list of ``(weight, bias)`` pairs where
``weight`` has shape ``(out_features, in_features)`` and ``bias`` shape
``(out_features,)`` (or ``None``). Activations between the layers must be
elementwise, because alignment re-indexes hidden neurons and only an elementwise
nonlinearity commutes with that re-indexing.

Alignment (``align``) goes layer by layer from the first hidden layer:

1. the incoming weights of the model being aligned are re-ordered by the previous
   layer's transport map (identity for the input layer: inputs are never permuted);
2. the ground cost between anchor neuron ``i`` and model neuron ``j`` is the squared
   Euclidean distance between their incoming weight vectors, with the bias carried
   as one more coordinate;
3. an optimal coupling ``P`` (shape ``(n, n)``) with uniform marginals is solved
   with exact EMD (``ot.emd``) or, optionally, entropic Sinkhorn (``ot.sinkhorn``);
4. the transport map ``T = P / P.sum(axis=1, keepdims=True)`` (each row a
   distribution over the model's neurons) is applied: ``W <- T @ W``, ``b <- T @ b``.

With exact EMD and equal widths, ``P`` is ``1/n`` times a permutation matrix, so ``T``
is that permutation and alignment only re-indexes neurons: the aligned model computes
exactly the same function. A soft (Sinkhorn) map makes each aligned neuron the
barycentre of the model neurons it is coupled with; this is *not* function
preserving, and it blurs neurons the more ``sinkhorn_reg`` grows.

The output layer's neurons are never permuted: only its incoming side is re-ordered (unless
``align_output=True``, one of the options that reconstruct the paper author's code; see
``align_layers``).
``fuse`` aligns every model to the first one and averages the aligned parameters.

Unequal hidden widths (a 64-wide and a 128-wide model) fuse into the first model's widths:
the coupling with uniform marginals gives each anchor neuron a share of the other model's
neurons. That is not function preserving (``align_layers`` says exactly what it computes).

Length: the paper's method (ground cost, EMD, the layer-by-layer re-ordering, averaging) and its
options (activation matching, the REPAIR correction, the notebook's reorder) are one algorithm, and
about 40 lines are this docstring.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np
import ot
import torch
from torch import nn

from renaissance.fusion.layers import LayerList, Model, _check_compatible, linear_layers, with_layers

# ---------------------------------------------------------------------------
# Optimal transport
# ---------------------------------------------------------------------------

def coupling(
    anchor: torch.Tensor,
    model: torch.Tensor,
    solver: Literal["emd", "sinkhorn"] = "emd",
    sinkhorn_reg: float = 0.05,
) -> torch.Tensor:
    """Optimal coupling ``P`` ``(n, m)`` (float64) between ``anchor``'s ``n`` and ``model``'s ``m``
    neurons, with uniform marginals: rows sum to ``1/n``, columns to ``1/m``.

    ``anchor``: ``(n, d)`` and ``model``: ``(m, d)`` neuron feature vectors (incoming weights,
    bias appended); the ground cost is their squared Euclidean distance. ``sinkhorn_reg`` is
    relative to the mean ground cost (the cost matrix is divided by its mean before Sinkhorn),
    so the same value means the same softness whatever the weights' scale.
    """
    a_np = anchor.detach().double().cpu().numpy()
    m_np = model.detach().double().cpu().numpy()
    cost = ot.dist(a_np, m_np, metric="sqeuclidean")
    mu = np.full(a_np.shape[0], 1.0 / a_np.shape[0])
    nu = np.full(m_np.shape[0], 1.0 / m_np.shape[0])
    if solver == "emd":
        plan = ot.emd(mu, nu, cost)
    elif solver == "sinkhorn":
        if sinkhorn_reg <= 0:
            raise ValueError(f"sinkhorn_reg must be positive, got {sinkhorn_reg}")
        scale = cost.mean() if cost.mean() > 0 else 1.0
        plan = ot.sinkhorn(mu, nu, cost / scale, sinkhorn_reg)
    else:
        raise ValueError(f"unknown solver {solver!r}: expected 'emd' or 'sinkhorn'")
    return torch.from_numpy(plan)


def transport_map(
    anchor: torch.Tensor,
    model: torch.Tensor,
    solver: Literal["emd", "sinkhorn"] = "emd",
    sinkhorn_reg: float = 0.05,
) -> torch.Tensor:
    """Row-normalised transport map from ``model``'s neurons onto ``anchor``'s.

    Returns ``T`` of shape ``(n, m)``, float64, rows summing to 1 (``coupling`` divided by its
    row sums), so that ``T @ model`` re-expresses the model's neurons in the anchor's order: each
    anchor neuron becomes the barycentre of the model neurons it is coupled with. Exact EMD with
    ``n == m`` gives a permutation matrix.
    """
    plan = coupling(anchor, model, solver=solver, sinkhorn_reg=sinkhorn_reg)
    return plan / plan.sum(dim=1, keepdim=True)


def align_layers(
    layers: LayerList,
    anchor: LayerList,
    solver: Literal["emd", "sinkhorn"] = "emd",
    sinkhorn_reg: float = 0.05,
    features: Sequence[tuple[torch.Tensor, torch.Tensor]] | None = None,
    align_output: bool = False,
    bias_in_cost: bool = True,
    reorder: Literal["map", "notebook"] = "map",
) -> tuple[LayerList, list[torch.Tensor]]:
    """Align ``layers`` onto ``anchor`` (both lists of ``(W, b)``, validated, same depth, input
    and output sizes; hidden widths may differ).

    Returns the aligned layers, in the anchor's widths, and the per-hidden-layer transport maps
    ``T`` (each ``(n, m)``: anchor width by model width).

    Unequal widths (``m != n``): each anchor neuron's own weights become the barycentre of the
    model neurons coupled with it (``T @ W``, rows of ``T`` summing to 1), and the next layer's
    incoming weights gather the model neurons' whole mass (``W @ Q.T`` with ``Q`` the coupling
    divided by its column sums): two model neurons coupled with one anchor neuron send their
    summed contribution through it. This is not function preserving: it is exact only where
    the coupled neurons compute the same thing. With equal widths ``Q = T`` and nothing changes.

    ``features``: per hidden layer, ``(model's, anchor's)`` neuron features ``(m, F)`` and
    ``(n, F)`` to take the ground cost from instead of the incoming weights (for example the
    neurons' activations on a batch of inputs: ``hidden_activations``).

    Three options reconstruct what the paper's author ran (``rl_policy_fusion_new.ipynb``), each
    off by default because it changes what the alignment means:

    - ``align_output=True``: the output layer is matched and permuted too (Algorithm 1 runs to
      ``i = N``), so output neurons (actions, classes) may swap places; then the returned maps
      include the output layer's;
    - ``bias_in_cost=False``: the ground cost uses the incoming weights alone, no bias coordinate;
    - ``reorder="notebook"``: the next layer's incoming weights are re-ordered by the *inverse*
      of the previous map (``W @ T`` instead of ``W @ T.T``), as the notebook's index
      bookkeeping does. With any permutation that is not its own inverse, the aligned model
      no longer computes the model's function. Needs exact EMD and equal widths.
    """
    if reorder not in ("map", "notebook"):
        raise ValueError(f"unknown reorder {reorder!r}: expected 'map' or 'notebook'")
    if reorder == "notebook" and solver != "emd":
        raise ValueError("reorder='notebook' needs exact EMD between layers of equal widths (a permutation)")
    aligned: LayerList = []
    maps: list[torch.Tensor] = []
    prev = None  # transport map of the previous layer; None = identity (raw inputs)
    for k, ((w, b), (w0, b0)) in enumerate(zip(layers, anchor)):
        dtype = w.dtype
        w = w.double()
        if prev is not None:
            # re-order incoming weights to the anchor's previous-layer order (or the notebook's inverse)
            w = w @ (prev if reorder == "notebook" else prev.T)
        last = k == len(layers) - 1
        if last and not align_output:
            # Output neurons have fixed meaning (class, action): never permuted.
            aligned.append((w.to(dtype), None if b is None else b.clone()))
            break
        if features is not None:
            feats, feats0 = (f.double() for f in features[k])
        else:
            feats = w if b is None or not bias_in_cost else torch.cat([w, b.double()[:, None]], dim=1)
            feats0 = w0.double() if b0 is None or not bias_in_cost else torch.cat([w0.double(), b0.double()[:, None]], dim=1)
        plan = coupling(feats0, feats, solver=solver, sinkhorn_reg=sinkhorn_reg)
        if reorder == "notebook" and plan.shape[0] != plan.shape[1]:
            raise ValueError("reorder='notebook' needs exact EMD between layers of equal widths (a permutation)")
        t = plan / plan.sum(dim=1, keepdim=True)
        new_w = t @ w
        new_b = None if b is None else (t @ b.double()).to(b.dtype)
        aligned.append((new_w.to(dtype), new_b))
        maps.append(t)
        if last:
            break
        prev = t if plan.shape[0] == plan.shape[1] else plan / plan.sum(dim=0, keepdim=True)
    return aligned, maps


def neurons_moved(maps: Sequence[torch.Tensor]) -> list[int]:
    """Per transport map ``T`` ``(n, m)`` (``align_layers``' maps), how many of the anchor's ``n``
    neurons take their largest mass from a model neuron of another index. All zeros: the alignment
    is the identity at every layer, so OT fusion averages the same pairs as naive averaging does."""
    return [int((t.argmax(dim=1) != torch.arange(t.shape[0])).sum()) for t in maps]


Activation = Callable[[torch.Tensor], torch.Tensor]


def activations_of(model: Model, activation: Activation | None = None) -> list[Activation]:
    """The elementwise function after each hidden layer: read from an ``nn.Sequential`` (the
    modules between two ``nn.Linear``), or ``activation`` for every layer of a list of pairs."""
    if isinstance(model, nn.Sequential):
        modules = list(model)
        idx = [k for k, m in enumerate(modules) if isinstance(m, nn.Linear)]
        return [nn.Sequential(*modules[i + 1: j]).eval() for i, j in zip(idx, idx[1:])]
    if activation is None:
        raise ValueError("a model given as (weight, bias) pairs needs activation= (e.g. torch.tanh) to be run")
    return [activation] * (len(model) - 1)


def hidden_activations(layers: LayerList, acts: Sequence[Activation], inputs: torch.Tensor) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """``(pre, post)`` activations ``(N, width)`` of every hidden layer on ``inputs`` ``(N, in)``, float64."""
    x, out = inputs.double(), []
    with torch.no_grad():
        for (w, b), act in zip(layers[:-1], acts):
            pre = x @ w.double().T + (0 if b is None else b.double())
            x = act(pre)
            out.append((pre, x))
    return out


def repair(fused: LayerList, parents: Sequence[LayerList], weights: np.ndarray, acts: Sequence[Activation],
           inputs: torch.Tensor, eps: float = 1e-8) -> LayerList:
    """REPAIR-style correction (Jordan et al., 2023): each fused hidden neuron's pre-activation on
    ``inputs`` is given the mean and std that are the weighted average of its matched parents'
    neurons (``parents``: already aligned to the fused model's neuron order), by an affine change
    of its incoming weights and bias, layer after layer (each layer sees the corrected ones below).
    A layer without a bias gets its std only (its mean stays where the scaling puts it)."""
    targets = [hidden_activations(p, acts, inputs) for p in parents]
    out = [(w.double().clone(), None if b is None else b.double().clone()) for w, b in fused]
    for k in range(len(out) - 1):
        pres = [t[k][0] for t in targets]
        mean = sum(float(wi) * z.mean(0) for wi, z in zip(weights, pres))
        std = sum(float(wi) * z.std(0) for wi, z in zip(weights, pres))
        z = hidden_activations(out, acts, inputs)[k][0]
        scale = torch.where(z.std(0) > eps, std / z.std(0).clamp_min(eps), torch.ones_like(std))
        w, b = out[k]
        # a layer without a bias has nowhere to carry the mean: only the std is restored there
        out[k] = (w * scale[:, None], None if b is None else (b - z.mean(0)) * scale + mean)
    return [(w.to(w0.dtype), None if b is None else b.to(b0.dtype)) for (w, b), (w0, b0) in zip(out, fused)]


def align(
    model: Model,
    to: Model,
    solver: Literal["emd", "sinkhorn"] = "emd",
    sinkhorn_reg: float = 0.05,
) -> Model:
    """Re-index ``model``'s hidden neurons onto ``to``'s (the anchor).

    Returns a new object of ``model``'s type. With ``solver="emd"`` and equal widths
    the result computes exactly ``model``'s function, neurons in the anchor's order. With
    unequal hidden widths it takes the anchor's widths (and, for ``nn.Sequential``, the
    anchor's modules) and is not function preserving (see ``align_layers``).
    """
    layers = linear_layers(model, "model")
    anchor = linear_layers(to, "anchor")
    _check_compatible([anchor, layers], ["anchor", "model"], widths_may_differ=True)
    aligned, _ = align_layers(layers, anchor, solver=solver, sinkhorn_reg=sinkhorn_reg)
    same = all(w.shape == w0.shape for (w, _), (w0, _) in zip(layers, anchor))
    return with_layers(model if same else to, aligned)


def _check_weights(weights: Sequence[float] | None, n: int) -> np.ndarray:
    if weights is None:
        return np.full(n, 1.0 / n)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (n,):
        raise ValueError(f"weights must have one entry per model ({n}), got {len(w)}")
    if not np.isfinite(w).all():
        raise ValueError(f"weights must be finite, got {list(weights)}")
    if (w < 0).any():
        raise ValueError(f"weights must be non-negative, got {list(weights)}")
    if abs(w.sum() - 1.0) > 1e-6:
        raise ValueError(f"weights must sum to 1, got sum {w.sum():.6g}")
    return w


def fuse(
    models: Sequence[Model],
    method: Literal["ot", "average"] = "ot",
    weights: Sequence[float] | None = None,
    solver: Literal["emd", "sinkhorn"] = "emd",
    sinkhorn_reg: float = 0.05,
    match: Literal["weights", "activations"] = "weights",
    inputs: torch.Tensor | None = None,
    correct: bool = False,
    activation: Activation | None = None,
    align_output: bool = False,
    bias_in_cost: bool = True,
    reorder: Literal["map", "notebook"] = "map",
) -> Model:
    """Fuse ``models`` into one model of the first model's type and shapes.

    ``method="ot"`` aligns every model onto the first with ``align`` and then averages (hidden
    widths may differ: the result has the first model's widths; see ``align_layers``);
    ``method="average"`` is the paper's naive baseline: average the raw parameters.
    ``weights`` (non-negative, summing to 1) weight the average; uniform by default.

    One-shot options (beyond the paper), both needing ``inputs`` ``(N, in)``, a batch the fused
    model should work on (for example the new task's data):

    - ``match="activations"``: the ground cost between two neurons is the squared distance of
      their activations on ``inputs`` instead of their incoming weights, so neurons are paired
      by what they compute;
    - ``correct=True``: after averaging, the REPAIR-style correction (``repair``) restores each
      fused neuron's pre-activation mean and std to the average of its matched parents'.

    ``activation``: the elementwise function between layers, needed for lists of pairs (an
    ``nn.Sequential`` carries its own). ``align_output``, ``bias_in_cost``, ``reorder``: the
    paper author's alignment (``align_layers``), for ``method="ot"``.
    """
    if isinstance(models, (nn.Module,)) or not isinstance(models, Sequence) or len(models) < 2:
        raise ValueError("fuse needs a sequence of at least two models")
    if method not in ("ot", "average"):
        raise ValueError(f"unknown method {method!r}: expected 'ot' or 'average'")
    w = _check_weights(weights, len(models))
    names = [f"model {i}" for i in range(len(models))]
    layer_lists = [linear_layers(m, n) for m, n in zip(models, names)]
    _check_compatible(layer_lists, names, widths_may_differ=method == "ot")
    if match not in ("weights", "activations"):
        raise ValueError(f"unknown match {match!r}: expected 'weights' or 'activations'")
    needs_inputs = match == "activations" or correct
    if needs_inputs and inputs is None:
        raise ValueError("match='activations' and correct=True need inputs= (a batch of the model's inputs)")
    acts = activations_of(models[0], activation) if needs_inputs else None
    if needs_inputs:
        for name, m in zip(names[1:], models[1:]):
            if list(map(repr, activations_of(m, activation))) != list(map(repr, acts)):
                raise ValueError(f"{name}'s activations differ from model 0's: models fused on inputs must share them")
    if needs_inputs:
        inputs = torch.as_tensor(inputs)
        if inputs.ndim != 2 or inputs.shape[1] != layer_lists[0][0][0].shape[1] or len(inputs) < 2:
            raise ValueError(f"inputs must have shape (N >= 2, {layer_lists[0][0][0].shape[1]}), "
                             f"got {tuple(inputs.shape)}")
        if not torch.isfinite(inputs).all():
            raise ValueError("inputs contain NaN or infinite values")
    anchor = layer_lists[0]
    if method == "ot":
        features = [None] * len(layer_lists)
        if match == "activations":
            posts = [[post.T for _, post in hidden_activations(ll, acts, inputs)] for ll in layer_lists]
            features = [list(zip(p, posts[0])) for p in posts]
        layer_lists = [anchor] + [
            align_layers(layers, anchor, solver=solver, sinkhorn_reg=sinkhorn_reg, features=f,
                         align_output=align_output, bias_in_cost=bias_in_cost, reorder=reorder)[0]
            for layers, f in zip(layer_lists[1:], features[1:])
        ]
    fused: LayerList = []
    for k in range(len(anchor)):
        fw = sum(float(wi) * layers[k][0].double() for wi, layers in zip(w, layer_lists))
        fb = None
        if anchor[k][1] is not None:
            fb = sum(float(wi) * layers[k][1].double() for wi, layers in zip(w, layer_lists)).to(anchor[k][1].dtype)
        fused.append((fw.to(anchor[k][0].dtype), fb))
    if correct:
        fused = repair(fused, layer_lists, w, acts, inputs)
    return with_layers(models[0], fused)

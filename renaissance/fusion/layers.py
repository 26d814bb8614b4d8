"""An MLP as ``fusion`` reads it: a list of ``(weight, bias)`` pairs, and back into the model's own type.

A model is either a ``torch.nn.Sequential`` of ``nn.Linear`` layers separated by elementwise
activations, or a plain list of ``(weight, bias)`` pairs where ``weight`` has shape
``(out_features, in_features)`` and ``bias`` shape ``(out_features,)`` (or ``None``).
Pure tensor code, below ``fusion``.
"""
from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Union

import torch
from torch import nn

Layer = tuple[torch.Tensor, Union[torch.Tensor, None]]
LayerList = list[Layer]
Model = Union[nn.Sequential, Sequence[Layer]]

#: Elementwise modules that may stand between two Linear layers: they commute with a
#: permutation of hidden neurons. Softmax-like modules are allowed after the last layer only.
ELEMENTWISE = (
    nn.ReLU, nn.ReLU6, nn.LeakyReLU, nn.PReLU, nn.ELU, nn.SELU, nn.CELU, nn.GELU,
    nn.SiLU, nn.Mish, nn.Tanh, nn.Sigmoid, nn.Softplus, nn.Softsign, nn.Hardtanh,
    nn.Hardswish, nn.Hardsigmoid, nn.Tanhshrink, nn.Identity, nn.Dropout,
)
OUTPUT_ONLY = (nn.Softmax, nn.LogSoftmax)


# ---------------------------------------------------------------------------
# Model <-> list of (weight, bias) pairs
# ---------------------------------------------------------------------------

def linear_layers(model: Model, name: str = "model") -> LayerList:
    """Return ``model``'s affine layers as a list of detached ``(W, b)`` pairs.

    ``W`` has shape ``(out, in)``, ``b`` shape ``(out,)`` or ``None``. Raises
    ``ValueError`` naming the offending layer for anything that cannot be aligned.
    """
    if isinstance(model, nn.Sequential):
        modules = list(model)
        linear_idx = [k for k, m in enumerate(modules) if isinstance(m, nn.Linear)]
        if not linear_idx:
            raise ValueError(f"{name}: contains no nn.Linear layer")
        for k, m in enumerate(modules):
            if isinstance(m, nn.Linear) or isinstance(m, ELEMENTWISE):
                continue
            if isinstance(m, OUTPUT_ONLY) and k > linear_idx[-1]:
                continue
            raise ValueError(
                f"{name}: module {k} ({type(m).__name__}) cannot be aligned; only nn.Linear "
                f"layers separated by elementwise activations are supported"
            )
        layers = [(modules[k].weight.detach(), None if modules[k].bias is None else modules[k].bias.detach())
                  for k in linear_idx]
    elif isinstance(model, (list, tuple)):
        layers = []
        for k, pair in enumerate(model):
            if not (isinstance(pair, (list, tuple)) and len(pair) == 2):
                raise ValueError(f"{name}: layer {k} is not a (weight, bias) pair")
            w, b = pair
            w = torch.as_tensor(w).detach()
            b = None if b is None else torch.as_tensor(b).detach()
            if w.ndim != 2:
                raise ValueError(f"{name}: layer {k} weight must be 2-D (out, in), got shape {tuple(w.shape)}")
            if b is not None and tuple(b.shape) != (w.shape[0],):
                raise ValueError(f"{name}: layer {k} bias has shape {tuple(b.shape)}, expected ({w.shape[0]},)")
            layers.append((w, b))
        if not layers:
            raise ValueError(f"{name}: has no layers")
        for k in range(1, len(layers)):
            if layers[k][0].shape[1] != layers[k - 1][0].shape[0]:
                raise ValueError(
                    f"{name}: layer {k} expects {layers[k][0].shape[1]} inputs but layer {k - 1} "
                    f"has {layers[k - 1][0].shape[0]} outputs"
                )
    else:
        raise ValueError(f"{name}: expected nn.Sequential or a list of (weight, bias) pairs, got {type(model).__name__}")
    for k, (w, b) in enumerate(layers):
        for what, t in (("weight", w), ("bias", b)):
            if t is not None and not torch.isfinite(t).all():
                raise ValueError(f"{name}: layer {k} {what} contains NaN or infinite values")
    return layers


def with_layers(template: Model, layers: LayerList) -> Model:
    """A copy of ``template`` (same type) whose affine layers hold ``layers``' values."""
    if isinstance(template, nn.Sequential):
        out = copy.deepcopy(template)
        linears = [m for m in out if isinstance(m, nn.Linear)]
        with torch.no_grad():
            for m, (w, b) in zip(linears, layers):
                m.weight.copy_(w)
                if m.bias is not None:
                    m.bias.copy_(b)
        return out
    return [(w.clone(), None if b is None else b.clone()) for w, b in layers]


def _check_compatible(layers: Sequence[LayerList], names: Sequence[str], widths_may_differ: bool = False) -> None:
    ref, ref_name = layers[0], names[0]
    for other, name in zip(layers[1:], names[1:]):
        if len(other) != len(ref):
            raise ValueError(f"{name} has {len(other)} linear layers but {ref_name} has {len(ref)} (different depths)")
        if other[0][0].shape[1] != ref[0][0].shape[1]:
            raise ValueError(
                f"{name} takes {other[0][0].shape[1]} inputs but {ref_name} takes {ref[0][0].shape[1]} "
                f"(different input sizes)"
            )
        if other[-1][0].shape[0] != ref[-1][0].shape[0]:
            raise ValueError(
                f"{name} has {other[-1][0].shape[0]} outputs but {ref_name} has {ref[-1][0].shape[0]} "
                f"(different output sizes)"
            )
        for k, ((w, b), (w0, b0)) in enumerate(zip(other, ref)):
            if w.shape != w0.shape and not widths_may_differ:
                raise ValueError(
                    f"layer {k}: {name} has shape {tuple(w.shape)} but {ref_name} has {tuple(w0.shape)} "
                    f"(different layer sizes; only method='ot' fuses unequal widths)"
                )
            if (b is None) != (b0 is None):
                raise ValueError(f"layer {k}: {name} and {ref_name} disagree on having a bias")


__all__ = ["ELEMENTWISE", "Layer", "LayerList", "Model", "OUTPUT_ONLY", "linear_layers", "with_layers"]

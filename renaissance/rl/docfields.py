"""Attribute docstrings into ``help()``: a dataclass's fields documented where they are declared.

The project documents each config field with a string right under it (CleanRL's style), which
Python keeps nowhere. ``document_fields`` reads them from the class's source (and its bases') and
appends a "Fields" section to the class docstring, so ``help(TaskConfig)`` shows every field with
its default and its one line.
"""
from __future__ import annotations

import ast
import dataclasses
import difflib
import inspect
import textwrap
from typing import Any


def field_docs(cls: type) -> dict[str, str]:
    """``{field: docstring}`` from the class body and its bases' (nearest first wins)."""
    out: dict[str, str] = {}
    for klass in cls.__mro__:
        try:
            source = textwrap.dedent(inspect.getsource(klass))
        except (OSError, TypeError):
            continue
        body = ast.parse(source).body
        if not body or not isinstance(body[0], ast.ClassDef):
            continue
        nodes = body[0].body
        for node, nxt in zip(nodes, nodes[1:]):
            if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(nxt, ast.Expr)
                    and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str)):
                out.setdefault(node.target.id, " ".join(nxt.value.value.split()))
    return out


def document_fields(cls: type) -> type:
    """Append each dataclass field, its default and its docstring to ``cls.__doc__``; returns ``cls``."""
    docs = field_docs(cls)
    lines = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = f" = {f.default!r}"
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            default = f" = {f.default_factory()!r}"  # type: ignore[misc]
        else:
            default = " (required)"
        lines.append(f"    {f.name}{default}\n        {docs.get(f.name, '')}".rstrip())
    cls.__doc__ = (cls.__doc__ or "").rstrip() + "\n\nFields:\n" + "\n".join(lines) + "\n"
    return cls


def check_keywords(cls: type, keywords: dict[str, Any]) -> None:
    """A ``TypeError`` for a keyword that is no field of dataclass ``cls``, naming the close match
    ("TaskConfig has no field 'treshold'; did you mean 'threshold'?") where the dataclass's own
    ``__init__`` would say only "unexpected keyword argument". Called from the config's ``__new__``,
    which sees the same keywords before ``__init__`` runs."""
    names = [f.name for f in dataclasses.fields(cls)]
    for key in keywords:
        if key not in names:
            close = difflib.get_close_matches(key, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; its fields: {', '.join(names)}"
            raise TypeError(f"{cls.__name__} has no field {key!r}{hint}")


__all__ = ["check_keywords", "document_fields", "field_docs"]

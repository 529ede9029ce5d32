"""A griffe extension (mkdocs.yml): the native module's objects are read from their stub, which has
the signatures and types but no docstrings; this copies each docstring from the compiled module,
where the Rust doc comments put them."""

from __future__ import annotations

import importlib
from typing import Any

import griffe

#: The compiled module whose stub (`_core.pyi`) griffe reads.
NATIVE = "trajscale._core"


class NativeDocstrings(griffe.Extension):
    """Fills the stub's missing docstrings from the imported native module."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        if pkg.path != NATIVE.split(".")[0]:
            return
        native = importlib.import_module(NATIVE)
        _fill(pkg[NATIVE.split(".", 1)[1]], native)


def _fill(obj: griffe.Object, runtime: Any) -> None:
    doc = getattr(runtime, "__doc__", None)
    if obj.docstring is None and isinstance(doc, str) and doc.strip() and not isinstance(runtime, (int, float, str, list)):
        obj.docstring = griffe.Docstring(doc, parent=obj)
    for name, member in obj.members.items():
        if member.is_alias or name.startswith("__"):
            continue
        value = getattr(runtime, name, None)
        if isinstance(value, property):
            value = value.fget
        if value is not None:
            _fill(member, value)

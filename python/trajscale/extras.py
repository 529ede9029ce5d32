"""Optional dependencies: a feature whose package is missing says, in one line, which extra installs it."""

from __future__ import annotations

import importlib
from types import ModuleType


class MissingExtra(ImportError, ValueError):
    """An optional package is not installed. A ``ValueError`` too, so the CLI prints it as its one
    line (``trajscale tune: error: ... pip install 'trajscale[tune]'``) instead of a traceback."""


def require(module: str, extra: str, feature: str) -> ModuleType:
    """The module ``module``, imported; if it is missing, :class:`MissingExtra` naming ``feature``
    (what needs it, e.g. ``trajscale tune``) and the extra of pyproject.toml that installs it."""
    try:
        return importlib.import_module(module)
    except ImportError as err:
        if err.name is not None and err.name != module and not module.startswith(f"{err.name}."):
            raise  # the package is there but one of its own imports failed: not ours to rename
        top = module.split(".")[0]
        raise MissingExtra(f"{feature} needs the `{top}` package: pip install 'trajscale[{extra}]'", name=top) from None

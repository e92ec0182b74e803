"""A stage package that loads its heavy modules on first use, so that its config is cheap to import.

``miracle --help`` builds every subcommand's options from the stages' config dataclasses, and importing
``stages.train.config`` runs ``stages/train/__init__.py`` first. A package ``__init__`` therefore imports
its config (and other light modules) eagerly and names the rest with :func:`lazy_exports`::

    from typing import TYPE_CHECKING

    from stages.common.lazy import lazy_exports
    from stages.train.config import TrainConfig

    if TYPE_CHECKING:  # what type checkers and readers see; at run time loaded on first use
        from stages.train.run import TrainResult, run

    __all__ = ["TrainConfig", "TrainResult", "run"]
    lazy_exports(__name__, {"TrainResult": "stages.train.run", "run": "stages.train.run"})

``from stages.train import run`` then imports ``stages.train.run`` (and torch) at that moment. As with an
eager ``from stages.train.run import run``, the package's ``run`` stays the function even once the submodule
``stages.train.run`` is imported (the import system's binding of the submodule over it is skipped).
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

__all__ = ["lazy_exports"]

_EXPORTS = "__lazy_exports__"


class _LazyPackage(types.ModuleType):
    """A package whose names in ``__lazy_exports__`` come from their modules on first access."""

    def __getattr__(self, name: str) -> Any:
        where = self.__dict__.get(_EXPORTS, {}).get(name)
        if where is None:
            msg = f"module {self.__name__!r} has no attribute {name!r}"
            raise AttributeError(msg)
        value = getattr(importlib.import_module(where), name)
        self.__dict__[name] = value
        return value

    def __setattr__(self, name: str, value: Any) -> None:
        submodule = isinstance(value, types.ModuleType) and value.__name__ == f"{self.__name__}.{name}"
        if submodule and name in self.__dict__.get(_EXPORTS, {}):
            return  # `import pkg.run` binding the module `run` over the exported function `run`
        super().__setattr__(name, value)

    def __dir__(self) -> list[str]:
        return sorted({*super().__dir__(), *self.__dict__.get(_EXPORTS, {})})


def lazy_exports(package: str, exports: dict[str, str]) -> None:
    """Let ``package`` (its ``__name__``) load each name of ``exports`` from its module (name -> module
    path) when it is first used (module docstring)."""
    module = sys.modules[package]
    module.__dict__[_EXPORTS] = dict(exports)
    module.__class__ = _LazyPackage

"""``miracle`` options generated from a stage's config dataclass: each setting is written once, in the config.

A config field becomes an option of its subcommand when its metadata has a ``help``::

    k: int = field(default=3, metadata={"help": "k-anonymity of age band, gender and degree"})

gives ``--k K`` with ``type=int``, ``default=3`` and the help ``k-anonymity of ... (default: 3)``: the default
is appended from the field, never restated. Metadata keys:

- ``help`` (required for an option): one line, without the default;
- ``flag``: the option's name when it is not ``--<field-name>`` (``_`` becomes ``-``), e.g. ``--age-band``;
- ``positional``: ``True`` for a positional argument;
- ``metavar``, ``choices`` (e.g. ``EXECUTORS``): as in ``argparse`` (a ``Literal[...]`` type gives choices);
- ``parse``: ``text -> value`` for types the annotation cannot give (a ``ValueError`` becomes the usage error
  ``argument --edges: <its message>``);
- ``group``: fields naming the same group are mutually exclusive options.

The type comes from the annotation (``int``, ``float``, ``str``, ``Path``, ``X | None``, ``Literal``). A
``bool`` field is a switch: ``--<name>`` sets ``True`` when the default is ``False``, ``--no-<name>`` sets
``False`` when it is ``True`` (its ``help`` says what the switch does). A field without a default that is not
positional is a required option. The parsed value of every field lands in ``args.<field name>``, and
:func:`build_config` turns ``args`` into the config (overrides for what the command computes itself).
"""

from __future__ import annotations

import argparse
import dataclasses
import types
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

__all__ = ["add_config_options", "build_config", "cli_fields"]

C = TypeVar("C")

_SCALARS: tuple[type, ...] = (int, float, str, Path)


def cli_fields(cls: type) -> list[dataclasses.Field[Any]]:
    """The fields of ``cls`` that are command-line options (their metadata has a ``help``)."""
    return [f for f in dataclasses.fields(cls) if "help" in f.metadata]


def _flag(f: dataclasses.Field[Any]) -> str:
    if "flag" in f.metadata:
        return str(f.metadata["flag"])
    name = f.name.replace("_", "-")
    return f"--no-{name}" if f.default is True else f"--{name}"


def _has_default(f: dataclasses.Field[Any]) -> bool:
    return f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING


def _default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None


def _shown(value: Any) -> str:
    if isinstance(value, tuple | list):
        return ",".join(str(v) for v in value) or "none"
    return str(value)


def _parser(f: dataclasses.Field[Any]) -> Callable[[str], Any]:
    parse: Callable[[str], Any] = f.metadata["parse"]

    def typed(text: str) -> Any:
        try:
            return parse(text)
        except ValueError as err:
            raise argparse.ArgumentTypeError(str(err)) from err

    typed.__name__ = f.name
    return typed


def _type_of(cls: type, f: dataclasses.Field[Any]) -> tuple[type | None, tuple[Any, ...] | None]:
    """The scalar type of ``f`` (``None`` for ``bool``) and the choices of a ``Literal``."""
    hint = typing.get_type_hints(cls)[f.name]
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        hint = next(a for a in typing.get_args(hint) if a is not type(None))
    if hint is bool:
        return None, None
    if typing.get_origin(hint) is typing.Literal:
        return str, typing.get_args(hint)
    if hint in _SCALARS:
        return hint, None
    msg = f"{cls.__name__}.{f.name}: type {hint} needs metadata 'parse' to be a command-line option"
    raise TypeError(msg)


def _kwargs(cls: type, f: dataclasses.Field[Any]) -> dict[str, Any]:
    meta = f.metadata
    help_text = str(meta["help"]).replace("%", "%%")
    kwargs: dict[str, Any] = {"dest": f.name}
    kind: Callable[[str], Any] | None
    choices: tuple[Any, ...] | None
    if "parse" in meta:
        kind, choices = _parser(f), None
    else:
        kind, choices = _type_of(cls, f)
    if kind is None:  # a switch
        kwargs["action"] = "store_false" if f.default is True else "store_true"
        kwargs["help"] = help_text
        return kwargs
    kwargs["type"] = kind
    choices = meta.get("choices", choices)
    if choices is not None:
        kwargs["choices"] = tuple(choices)
    if "metavar" in meta:
        kwargs["metavar"] = meta["metavar"]
    if _has_default(f):
        default = _default(f)
        kwargs["default"] = default
        if default not in (None, (), ""):
            help_text += f" (default: {_shown(default)})".replace("%", "%%")
    elif not meta.get("positional"):
        kwargs["required"] = True
    kwargs["help"] = help_text
    return kwargs


def add_config_options(parser: argparse.ArgumentParser, cls: type) -> None:
    """Add an argument for every option field of the config dataclass ``cls`` (module docstring)."""
    groups: dict[str, argparse._MutuallyExclusiveGroup] = {}
    for f in cli_fields(cls):
        kwargs = _kwargs(cls, f)
        if f.metadata.get("positional"):
            kwargs.pop("dest")
            kwargs.setdefault("metavar", f.metadata.get("flag", f.name.upper()))
            parser.add_argument(f.name, **kwargs)
            continue
        target: argparse.ArgumentParser | argparse._MutuallyExclusiveGroup = parser
        if "group" in f.metadata:
            name = str(f.metadata["group"])
            if name not in groups:
                groups[name] = parser.add_mutually_exclusive_group()
            target = groups[name]
        flag = _flag(f)
        if "type" in kwargs and "choices" not in kwargs:
            kwargs.setdefault("metavar", flag.lstrip("-").replace("-", "_").upper())
        target.add_argument(flag, **kwargs)


def build_config(cls: type[C], args: argparse.Namespace, **overrides: Any) -> C:
    """``cls`` from the parsed option fields of ``args``, with ``overrides`` (values the command computes)."""
    values = {f.name: getattr(args, f.name) for f in cli_fields(cls)}
    return cls(**{**values, **overrides})

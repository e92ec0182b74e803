"""Reading a grid: a JSON file, JSON text, or the inline form ``axis=v1,v2;setting=value``.

JSON: ``{"tiers": [null, 3, [10, 20]], "seeds": [0, 1], "curricula": ["best-first", "none"],
"features": ["relative", "position"], "stimulus": ["causal", "centre"], "train": {"folds": 5,
"epochs": 8}}``; a missing axis has its single default (tiers as in the dataset, seed 0, ``best-first``,
``relative``, ``causal``).

Inline: ``tiers=3,10/20;seeds=0,1;curricula=best-first,none;stimulus=causal,centre;folds=5``: the five
axes take comma-separated values (tiers ``data`` = as in the dataset, ``3`` = three bins, ``10/20`` =
edges 10 and 20); any other ``name=value`` is a training setting shared by every run (a field of the
training stage's config, checked by the pipeline), its value read as JSON where it parses (``20``,
``0.01``, ``true``, ``[64,64]``) and as text otherwise.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from stages.sweep.config import AXES, SweepGrid, TierSpec
from stages.sweep.errors import GridError

__all__ = ["grid_from_mapping", "grid_to_mapping", "parse_grid"]


def _frozen(value: Any) -> Any:
    """JSON lists become tuples (hashable, and what the frozen configs hold)."""
    return tuple(_frozen(v) for v in value) if isinstance(value, list) else value


def _tier(value: Any) -> TierSpec:
    return None if value is None else _frozen(value)


def grid_from_mapping(doc: Any, where: str) -> SweepGrid:
    """A :class:`SweepGrid` from the JSON form (``where`` names the source in errors)."""
    if not isinstance(doc, dict):
        raise GridError(f"{where}: a grid is a JSON object with keys {', '.join(AXES)}, train")
    unknown = sorted(set(doc) - {*AXES, "train"})
    if unknown:
        raise GridError(f"{where}: unknown grid keys {unknown}; use {', '.join(AXES)} and train")
    kwargs: dict[str, Any] = {}
    for axis in AXES:
        if axis in doc:
            values = doc[axis]
            if not isinstance(values, list):
                raise GridError(f"{where}: grid {axis!r} must be a list of values, got {values!r}")
            kwargs[axis] = tuple(_tier(v) for v in values) if axis == "tiers" else tuple(values)
    train = doc.get("train", {})
    if not isinstance(train, dict):
        raise GridError(f"{where}: grid 'train' must be an object of training settings, got {train!r}")
    kwargs["train"] = tuple(sorted((str(k), _frozen(v)) for k, v in train.items()))
    try:
        return SweepGrid(**kwargs)
    except GridError as err:
        raise GridError(f"{where}: {err}") from err


def grid_to_mapping(grid: SweepGrid) -> dict[str, Any]:
    """The JSON form of ``grid`` (``grid_from_mapping`` reads it back to an equal grid)."""
    doc: dict[str, Any] = {
        axis: [list(v) if isinstance(v, tuple) else v for v in getattr(grid, axis)] for axis in AXES
    }
    doc["train"] = {k: list(v) if isinstance(v, tuple) else v for k, v in grid.train}
    return doc


def _inline_tier(text: str) -> int | list[int] | None:
    if text in ("data", "dataset"):
        return None
    try:
        parts = [int(p) for p in text.split("/")]
    except ValueError as err:
        raise GridError(f"grid tiers {text!r}: use data, a tier count (3) or edges (10/20)") from err
    return parts[0] if len(parts) == 1 else parts


def _inline_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _parse_inline(text: str) -> SweepGrid:
    doc: dict[str, Any] = {"train": {}}
    for part in filter(None, (p.strip() for p in text.split(";"))):
        name, sep, value = part.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise GridError(f"grid {part!r}: write name=value (axes take v1,v2), parts separated by ';'")
        if name in doc or name in doc["train"]:
            raise GridError(f"grid {name!r} is given twice")
        if name == "tiers":
            doc[name] = [_inline_tier(v.strip()) for v in value.split(",")]
        elif name == "seeds":
            try:
                doc[name] = [int(v) for v in value.split(",")]
            except ValueError as err:
                raise GridError(f"grid seeds {value!r}: give integers, e.g. seeds=0,1,2") from err
        elif name in AXES:
            doc[name] = [v.strip() for v in value.split(",")]
        else:
            doc["train"][name] = _inline_value(value)
    return grid_from_mapping(doc, "--grid")


def parse_grid(text: str) -> SweepGrid:
    """The grid in ``text``: a path to a JSON file, JSON text, or the inline form (module docstring)."""
    stripped = text.strip()
    if stripped.startswith("{"):
        try:
            return grid_from_mapping(json.loads(stripped), "--grid")
        except json.JSONDecodeError as err:
            raise GridError(f"--grid: not valid JSON ({err.msg} at column {err.colno})") from err
    path = Path(stripped)
    if path.suffix == ".json" or path.is_file():
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except OSError as err:
            raise GridError(f"{path}: cannot read the grid file ({err.strerror or err})") from err
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise GridError(f"{path}: not a JSON grid ({err}); see `miracle sweep --help`") from err
        return grid_from_mapping(doc, str(path))
    if "=" not in stripped:
        raise GridError(f"--grid {text!r}: neither a grid file nor inline axes like seeds=0,1;curricula=none")
    return _parse_inline(stripped)

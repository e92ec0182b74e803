"""Data contracts: JSON Schemas for every MCAP channel, the manifest and the artifacts.

``schemas`` imports nothing of the project. Schema files live in ``schemas/json/<name>.json``; a schema's
name is its file stem (``foxglove.PoseInFrame``, ``miracle.manifest``, ...). Validation happens at every
boundary: where a stage writes a record and where a stage (or a receiving lab) reads one.

Every ``pattern`` means the whole string: it starts with ``^`` and ends with :data:`WHOLE_STRING_END`,
``$(?!\\n)``. ECMA-262 (``jsonschema_rs``, browsers, most validators) reads ``$`` as the end of the string;
Python's ``re.search`` (``jsonschema``) also matches ``$`` before a final line break, which the lookahead
refuses, so ``"abc\\n"`` is refused by both (``tests/schemas/test_patterns.py`` checks every pattern).

``jsonschema`` is imported on the first validation, not with the package: ``schemas.errors`` and the
schema files stay cheap to import (``miracle --help`` loads them).
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from schemas.errors import (
    ArtifactError,
    ConfigError,
    InputError,
    LockError,
    MiracleError,
    SchemaError,
)

if TYPE_CHECKING:
    import jsonschema

__all__ = [
    "WHOLE_STRING_END",
    "ArtifactError",
    "ConfigError",
    "InputError",
    "LockError",
    "MiracleError",
    "SchemaError",
    "available",
    "load_schema",
    "schema_bytes",
    "validate",
    "validator",
]

#: How every pattern of the schemas ends, so that it means the whole string in every engine (docstring).
WHOLE_STRING_END = r"$(?!\n)"


def available() -> list[str]:
    """Names of every schema shipped in ``schemas/json``."""
    root = resources.files("schemas") / "json"
    return sorted(p.name[: -len(".json")] for p in root.iterdir() if p.name.endswith(".json"))


@cache
def schema_bytes(name: str) -> bytes:
    """The schema file's exact bytes (what goes into an MCAP Schema record)."""
    path = resources.files("schemas") / "json" / f"{name}.json"
    if not path.is_file():
        msg = f"no schema named {name!r} in schemas/json (known: {', '.join(available())})"
        raise SchemaError(msg)
    return path.read_bytes()


@cache
def load_schema(name: str) -> dict[str, Any]:
    """The parsed schema ``name``."""
    schema: dict[str, Any] = json.loads(schema_bytes(name))
    return schema


@cache
def validator(name: str) -> jsonschema.protocols.Validator:
    """A compiled validator for ``name`` (cached: validating in a loop stays cheap)."""
    import jsonschema  # noqa: PLC0415 - loaded on the first validation (module docstring)

    schema = load_schema(name)
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema, format_checker=cls.FORMAT_CHECKER)


@cache
def _fast_validator(name: str) -> Any:
    """``jsonschema_rs``'s compiled validator for ``name``, or None without the package. Built from the
    parsed schema itself: the ``jsonschema`` validator (its import and ``check_schema``, most of a
    process's set-up) is built only when a record is refused (``tests/schemas`` checks every schema)."""
    try:
        import jsonschema_rs  # noqa: PLC0415 - optional speed-up, loaded once per schema
    except ImportError:
        return None
    return jsonschema_rs.validator_for(load_schema(name))


def _fast_accepts(name: str, record: Any) -> bool:
    """Whether the compiled validator accepts ``record``. It is never more lenient than ``jsonschema`` on
    these schemas (their patterns end in :data:`WHOLE_STRING_END`, so both read them alike), so a record
    it accepts is valid, and a record it refuses is judged, and its error worded, by :func:`validator`."""
    fast = _fast_validator(name)
    if fast is None:
        return False
    try:
        return bool(fast.is_valid(record))
    except (ValueError, TypeError, OverflowError):  # a value it cannot convert (a huge int, a set, ...)
        return False


def validate(name: str, record: Any, where: str) -> None:
    """Raise :class:`SchemaError` naming ``where`` (a file, a topic) if ``record`` breaks schema ``name``.
    A compiled validator answers first (hundreds of times faster; the ingest benchmark depends on it)."""
    if _fast_accepts(name, record):
        return
    import jsonschema  # noqa: PLC0415 - loaded with the first validator

    error = jsonschema.exceptions.best_match(validator(name).iter_errors(record))
    if error is not None:
        path = "/".join(str(p) for p in error.absolute_path) or "<root>"
        message = error.message
        if error.validator == "not" and isinstance(error.schema, dict) and "description" in error.schema:
            message = f"{error.instance!r} is refused: {error.schema['description']}"  # not the regex
        msg = f"{where}: does not match schema {name!r} at {path}: {message[:300]}"
        raise SchemaError(msg)

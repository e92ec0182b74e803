"""The rules of Foxglove's JSON Schema parser, applied to a schema: what Foxglove (and Lichtblick) can open.

A port of ``parseJsonSchema`` in ``packages/mcap-support/src/parseJsonSchema.ts`` (foxglove/studio; the
same file in the Lichtblick fork). That parser turns a message's JSON Schema into datatypes and refuses
anything it does not know, which makes Foxglove drop the whole channel. Its rules, walked property by
property from the root:

- every object (the root, a nested object, an array's object items) has ``"type": "object"`` and a
  ``properties`` map; ``$ref`` is never resolved;
- a property with ``oneOf`` is an enum: every alternative must be a numeric ``const``;
- otherwise its ``type`` is one string of ``boolean``, ``string`` (``contentEncoding`` absent or
  ``base64``), ``number``, ``integer``, ``object`` or ``array``; ``null``, a list of types or no type
  at all is refused;
- an array has ``items`` whose ``type`` is ``boolean``, ``string`` (no ``contentEncoding``), ``number``,
  ``integer`` or ``object`` (arrays of arrays are refused).

:func:`foxglove_parse` returns the datatypes Foxglove would build (``{type name: [(field, type), ...]}``)
or raises :class:`FoxgloveSchemaError` with the message Foxglove shows.
"""

from __future__ import annotations

from typing import Any

from schemas.errors import SchemaError

__all__ = ["FoxgloveSchemaError", "foxglove_parse", "foxglove_problem"]

Datatypes = dict[str, list[tuple[str, str]]]
_SCALARS = {"boolean": "bool", "number": "float64", "integer": "uint32"}


class FoxgloveSchemaError(SchemaError):
    """A JSON Schema that Foxglove's parser refuses (the message is the one Foxglove would give)."""


def _string(schema: dict[str, Any], path: str, in_array: bool) -> str:
    encoding = schema.get("contentEncoding")
    if encoding is None:
        return "string"
    if encoding == "base64" and not in_array:
        return "uint8[]"
    where = "for array item " if in_array else "in "
    raise FoxgloveSchemaError(f"Unsupported contentEncoding {encoding!r} {where}{path}")


def _array(schema: dict[str, Any], type_name: str, path: str, out: Datatypes) -> str:
    items = schema.get("items")
    if not isinstance(items, dict):
        raise FoxgloveSchemaError(f"Cannot read properties of undefined (reading 'type') for {path}.items")
    kind = items.get("type")
    if kind == "string":
        return _string(items, path, in_array=True) + "[]"
    if isinstance(kind, str) and kind in _SCALARS:
        return _SCALARS[kind] + "[]"
    if kind == "object":
        _object(items, type_name, path, out)
        return type_name + "[]"
    raise FoxgloveSchemaError(f"Unsupported type {_js(kind)} for array item {path}")


def _field(name: str, schema: dict[str, Any], type_name: str, path: str, out: Datatypes) -> str:
    one_of = schema.get("oneOf")
    if isinstance(one_of, list):
        if all(isinstance(a, dict) and _is_number(a.get("const")) for a in one_of):
            return "uint32 (enum)"
        raise FoxgloveSchemaError(f"Unsupported type for {path}: oneOf alternatives must have number values")
    kind = schema.get("type")
    if kind == "string":
        return _string(schema, path, in_array=False)
    if isinstance(kind, str) and kind in _SCALARS:
        return _SCALARS[kind]
    if kind == "object":
        _object(schema, f"{type_name}.{name}", path, out)
        return f"{type_name}.{name}"
    if kind == "array":
        return _array(schema, f"{type_name}.{name}", path, out)
    raise FoxgloveSchemaError(f"Unsupported type {_js(kind)} for {path}")


def _object(schema: dict[str, Any], type_name: str, path: str, out: Datatypes) -> None:
    if schema.get("type") != "object":
        raise FoxgloveSchemaError(
            f'Expected "type": "object" for schema {type_name}, got {_js(schema.get("type"))}'
        )
    properties = schema.get("properties")
    if not isinstance(properties, dict):
        raise FoxgloveSchemaError(
            f"Cannot convert undefined or null to object ({type_name} has no properties)"
        )
    fields = []
    for name, sub in properties.items():
        where = f"{path}.{name}" if path else name
        if not isinstance(sub, dict):
            raise FoxgloveSchemaError(f"Unsupported type undefined for {where}")
        fields.append((name, _field(name, sub, type_name, where, out)))
    out[type_name] = fields


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _js(value: Any) -> str:
    """``JSON.stringify`` of a type value as Foxglove prints it (``undefined`` when absent)."""
    if value is None:
        return "undefined"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value).replace("'", '"').replace(" ", "")


def foxglove_parse(schema: dict[str, Any], name: str) -> Datatypes:
    """The datatypes Foxglove builds from ``schema`` (root type ``name``); raises when it refuses it."""
    out: Datatypes = {}
    _object(schema, name, "", out)
    return out


def foxglove_problem(schema: dict[str, Any], name: str) -> str | None:
    """Foxglove's error for ``schema`` or ``None`` when Foxglove parses it."""
    try:
        foxglove_parse(schema, name)
    except FoxgloveSchemaError as err:
        return str(err)
    return None

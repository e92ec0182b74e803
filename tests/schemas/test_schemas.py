"""Every shipped schema is a valid JSON Schema whose title is its name; validation errors name the place."""

from __future__ import annotations

import json

import pytest

import schemas
from schemas.errors import SchemaError


@pytest.mark.parametrize("name", schemas.available())
def test_schema_is_valid_and_titled(name: str) -> None:
    schema = schemas.load_schema(name)
    schemas.validator(name)  # check_schema raises on an invalid schema
    assert schema.get("title") == name
    assert json.loads(schemas.schema_bytes(name)) == schema


def test_unknown_schema_is_named() -> None:
    with pytest.raises(SchemaError, match="no schema named 'nope'"):
        schemas.load_schema("nope")


def test_validate_names_where_and_path(monkeypatch: pytest.MonkeyPatch) -> None:
    name = "test.tiny"
    schema = {"title": name, "type": "object", "properties": {"n": {"type": "integer"}}, "required": ["n"]}
    monkeypatch.setattr(
        schemas, "validator", lambda _n: __import__("jsonschema").Draft202012Validator(schema)
    )
    monkeypatch.setattr(schemas, "load_schema", lambda _n: schema)  # what the compiled validator reads
    schemas.validate(name, {"n": 3}, "x.json")
    with pytest.raises(SchemaError, match=r"x\.json: does not match schema 'test.tiny' at n"):
        schemas.validate(name, {"n": "three"}, "x.json")

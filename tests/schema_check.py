"""Validators of the shipped JSON Schemas, for tests (a module of its own: tests/ui has a
conftest too, so ``from conftest import ...`` would be ambiguous)."""

from __future__ import annotations

from typing import Any

_VALIDATORS: dict[str, Any] = {}


def schema_validator(name: str):
    """A jsonschema validator of the shipped ``name`` schema ("scenario" or "report")."""
    if name not in _VALIDATORS:
        from jsonschema import Draft202012Validator

        from polyform_gui.core.schemas import load_schema

        schema = load_schema(name)
        Draft202012Validator.check_schema(schema)
        _VALIDATORS[name] = Draft202012Validator(schema)
    return _VALIDATORS[name]

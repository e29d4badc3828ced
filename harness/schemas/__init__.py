"""The JSON Schemas (Draft 2020-12) of the files the harness reads back, shipped in the package.

``results.schema.json`` declares ``results.json``, ``manifest.schema.json`` a
golden ``manifest.json``; other tools may validate either file with them.
:func:`problem` checks a parsed document against one and says, in one line,
where the first value out of shape is and what it should be:
``scenes[2].frames[0].status: missing``, ``tolerance.x: expected a number,
found true``.  A schema's ``title`` is what its value must be, in words, where
the type alone would not say it (``a SHA-256 in hex``): the message of a
wrong type, constant, choice or pattern there.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable
from functools import cache
from importlib.resources import files
from typing import Any

import fastjsonschema
from jsonschema import Draft202012Validator  # type: ignore[import-untyped]  # ships no types

from harness.files.json_files import json_kind

_WORDS = {"string": "a string", "integer": "a whole number", "number": "a number",
          "boolean": "true or false", "object": "an object", "array": "an array"}  # fmt: skip
_TITLED = frozenset({"type", "const", "enum", "pattern"})  # keywords whose failure a title says
_NULL = {"type": "null"}
_PLAIN_KEY = re.compile(r"[\w-]+")


def schema(name: str) -> dict[str, Any]:
    """The schema ``harness/schemas/<name>.schema.json``."""
    text = files(__name__).joinpath(f"{name}.schema.json").read_text(encoding="utf-8")
    document: dict[str, Any] = json.loads(text)
    return document


@cache
def _validator(name: str) -> Any:
    return Draft202012Validator(schema(name))


@cache
def _compiled(name: str) -> Any:
    return fastjsonschema.compile(schema(name))


def problem(name: str, document: object) -> str | None:
    """``place: what is wrong`` for the first value of ``document`` out of the shape of
    schema ``name``; ``None`` if it has that shape.

    A document is first checked by the schema compiled to Python (fastjsonschema),
    which takes a large results file in a fraction of jsonschema's time; only one
    out of shape is walked again by jsonschema, whose errors say where and what."""
    try:
        _compiled(name)(document)
        return None
    except fastjsonschema.JsonSchemaException:
        pass
    error = next(iter(_validator(name).iter_errors(document)), None)
    if error is None:
        return None
    while error.context:  # not null, so the other branch of anyOf [null, X] says what is wrong
        error = next(e for e in error.context if e.schema != _NULL)
    path = list(error.absolute_path)
    if error.validator == "required":
        path.append(next(key for key in error.validator_value if key not in error.instance))
        text = "missing"
    elif error.validator == "minItems":
        text = f"expected at least {error.validator_value} item(s), found {len(error.instance)}"
    elif expected := _expected(error.schema, error.validator, error.validator_value):
        text = f"expected {expected}, found {json_kind(error.instance)}"
    else:
        text = error.message
    return f"{_spelled(path)}: {text}" if path else text


def _expected(schema: object, keyword: str, value: Any) -> str | None:
    if isinstance(schema, dict) and "title" in schema and keyword in _TITLED:
        return str(schema["title"])
    if keyword == "type":  # of a nullable value, the type it has when not null
        types = [value] if isinstance(value, str) else [t for t in value if t != "null"]
        return " or ".join(_WORDS[t] for t in types)
    if keyword == "enum":
        return f"one of ({', '.join(map(str, value))})"
    return None


def _spelled(path: Iterable[str | int]) -> str:
    """``scenes[2].frames[0].status``; ``exempt['odd key']``."""
    text = ""
    for key in path:
        if isinstance(key, int):
            text += f"[{key}]"
        elif _PLAIN_KEY.fullmatch(key):
            text += f".{key}" if text else key
        else:
            text += f"[{key!r}]"
    return text

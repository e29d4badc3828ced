"""JSON files that may be hostile, read one way: capped, UTF-8, parsed without surprises.

:func:`read_json` reads a file (a manifest, another job's results) through
:func:`~harness.files.bounded_files.read_bounded` and parses it as UTF-8 JSON.  Each way
it can fail, a document nested too deep or a number too long for Python's integers
included, is a :class:`JsonFileError` saying what is wrong, without the path, for the
caller to put in its own words.  :func:`json_kind` names a parsed value for a message.
What a document must hold is each caller's schema (:mod:`harness.store.manifest`,
:mod:`harness.results.reader`).
"""

from __future__ import annotations

import json
from pathlib import Path

from harness.errors import HarnessError
from harness.files.bounded_files import read_bounded


class JsonFileError(HarnessError):
    """A file is not JSON text (the message does not name the file)."""


def read_json(path: Path, limit: int) -> object:
    """The parsed document of ``path``; :class:`~harness.files.bounded_files.FileRefused` (naming
    the file) if it is not a regular file of at most ``limit`` bytes."""
    data = read_bounded(path, limit)
    try:
        return json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise JsonFileError(f"not UTF-8 text at byte {exc.start}") from None
    except RecursionError:
        raise JsonFileError("nested too deep") from None
    except json.JSONDecodeError as exc:
        raise JsonFileError(f"not JSON: {exc.msg} at line {exc.lineno}") from None
    except ValueError as exc:  # an integer of more digits than Python converts
        raise JsonFileError(f"not JSON that can be read: {exc}") from None


def json_kind(value: object) -> str:
    """What a parsed JSON value is, for a message: ``an object``, ``the string 'x'``."""
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, str):
        return "a string" if len(value) > 40 else f"the string {value!r}"
    return {dict: "an object", list: "an array", int: "a number", float: "a number"}.get(
        type(value), type(value).__name__
    )

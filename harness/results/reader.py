"""The one reader of ``results.json``, and the shape it enforces.

In: a results file, often another job's, another machine's or an earlier harness's; out:
:func:`read_results_document`, its document, read as
:func:`harness.files.json_files.read_json` reads and checked against
``harness/schemas/results.schema.json`` (:mod:`harness.schemas`) before any of it is
used, or a :class:`ResultsInvalid`: one line naming the file and the place in it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from harness import schemas
from harness.errors import HarnessError, UsageError
from harness.files.json_files import JsonFileError, json_kind, read_json
from harness.results.model import SCHEMA_VERSION

MAX_RESULTS_BYTES = 256 * 2**20  # a run's record: about 3 KB a frame


class ResultsInvalid(UsageError):
    """A results file cannot be read, is not JSON, or does not have the declared shape."""


def read_results_document(path: Path) -> dict[str, Any]:
    """The document of the results file at ``path``, of the declared shape; a
    :class:`ResultsInvalid` naming the file otherwise."""
    if not os.path.lexists(path):  # false for a path that cannot be, too (a name too long)
        raise ResultsInvalid(f"{path}: no such results file")
    try:
        document = read_json(path, MAX_RESULTS_BYTES)
    except JsonFileError as exc:
        raise ResultsInvalid(f"{path}: not a results file ({exc})") from None
    except HarnessError as exc:  # not a regular file, too large, unreadable
        raise ResultsInvalid(str(exc)) from None
    validate_results(document, path)
    assert isinstance(document, dict)  # as validated
    return document


def validate_results(document: object, path: Path) -> None:
    """Raise :class:`ResultsInvalid` unless ``document`` has the declared shape."""
    if not isinstance(document, dict):
        found = json_kind(document)
        raise ResultsInvalid(f"{path}: not a results file (expected a JSON object, found {found})")
    if document.get("schema") != SCHEMA_VERSION:
        raise ResultsInvalid(
            f"{path}: results schema {document.get('schema')!r} is not supported "
            f"(this harness reads schema {SCHEMA_VERSION})"
        )
    if problem := schemas.problem("results", document):
        raise ResultsInvalid(f"{path}: not a results file this harness can read ({problem})")

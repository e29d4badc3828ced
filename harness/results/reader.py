"""The one reader of ``results.json``, and the shape it enforces.

``check``, ``update``, ``accept`` and ``merge`` write a results file
(:func:`harness.results.model.run_to_json`); ``report``, ``merge``, ``accept
--from`` and the pytest plugin read one back, often from another job's
artifact, another machine or an earlier harness.
:func:`read_results_document` reads it as
:func:`harness.files.json_files.read_json` does (a size cap, only a regular file,
UTF-8, JSON), and checks it against ``harness/schemas/results.schema.json``
(:mod:`harness.schemas`) before any of it is used.  A file that fails is a
:class:`ResultsInvalid`: one line naming the file and the place in it, as
``scenes[2].frames[0].status: missing``.

Only what the readers cannot do without is required; every other key
declared is checked where present, so the file of an earlier harness of
the same schema, which lacks some of them, still reads.  Keys not declared
are ignored (a later harness may add some).  The shape is of each value
alone; what the values must say of each other (a frame in the plan, no unit
in two shards) is the reader's to check.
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

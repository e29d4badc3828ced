"""The declared shape of ``results.json``, and the one reader that enforces it.

``check``, ``update``, ``accept`` and ``merge`` write a results file
(:func:`harness.results.model.run_to_json`); ``report``, ``merge``, ``accept
--from`` and the pytest plugin read one back, often from another job's
artifact, another machine or an earlier harness.
:func:`read_results_document` reads it as
:func:`harness.files.json_files.read_json` does (a size cap, only a regular file,
UTF-8, JSON), and checks it against :data:`DOCUMENT` before any of it is
used.  A file that fails is a :class:`ResultsInvalid`: one line naming the
file and the place in it, as ``scenes[2].frames[0].status: missing``.

Only what the readers cannot do without is required; every other key
declared is checked where present, so the file of an earlier harness of
the same schema, which lacks some of them, still reads.  Keys not declared
are ignored (a later harness may add some).  The shape is of each value
alone; what the values must say of each other (a frame in the plan, no unit
in two shards) is the reader's to check.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.errors import HarnessError, UsageError
from harness.files.json_files import JsonFileError, json_kind, read_json
from harness.results.model import SCHEMA_VERSION, Status

MAX_RESULTS_BYTES = 256 * 2**20  # a run's record: about 3 KB a frame


class ResultsInvalid(UsageError):
    """A results file cannot be read, is not JSON, or does not have the declared shape."""


#: Where a value is in the document: ``(where its container is, its key or index)``, or
#: ``()`` for the document itself; spelled out (:func:`_spelled`) only for a message.
Where = tuple[Any, ...]


class _Mismatch(Exception):
    """Where in a document a value is not what was declared, and what was."""

    def __init__(self, where: Where, problem: str) -> None:
        super().__init__(f"{_spelled(where)}: {problem}")


def _spelled(where: Where) -> str:
    """``scenes[2].frames[0].status``."""
    keys: list[str | int] = []
    while where:
        where, key = where
        keys.append(key)
    text = ""
    for key in reversed(keys):
        if isinstance(key, int):
            text += f"[{key}]"
        elif not key.isidentifier():  # a key of the file's own (exempt, provenance)
            text += f"[{key!r}]"
        else:
            text += f".{key}" if text else key
    return text


#: Checks one value: raises :class:`_Mismatch` with the value's place in the document.
Shape = Callable[[object, Where], None]


def _of_type(types: type | tuple[type, ...], expected: str, *, bools: bool = False) -> Shape:
    """A value of ``types`` (``bool`` counts as a number only with ``bools``)."""

    def check(value: object, where: Where) -> None:
        if not isinstance(value, types) or (isinstance(value, bool) and not bools):
            raise _Mismatch(where, f"expected {expected}, found {json_kind(value)}")

    return check


TEXT = _of_type(str, "a string")
INTEGER = _of_type(int, "a whole number")
NUMBER = _of_type((int, float), "a number")
BOOLEAN = _of_type(bool, "true or false", bools=True)
OBJECT = _of_type(dict, "an object")


def one_of(*values: str) -> Shape:
    """One of the strings ``values``."""
    allowed, expected = frozenset(values), f"one of ({', '.join(values)})"

    def check(value: object, where: Where) -> None:
        if not isinstance(value, str) or value not in allowed:
            raise _Mismatch(where, f"expected {expected}, found {json_kind(value)}")

    return check


def nullable(shape: Shape) -> Shape:
    """``null``, or a value of ``shape``."""

    def check(value: object, where: Where) -> None:
        if value is not None:
            shape(value, where)

    return check


def list_of(shape: Shape, *, least: int = 0) -> Shape:
    """An array of at least ``least`` items, each of ``shape``."""

    def check(value: object, where: Where) -> None:
        if not isinstance(value, list):
            raise _Mismatch(where, f"expected an array, found {json_kind(value)}")
        if len(value) < least:
            raise _Mismatch(where, f"expected at least {least} item(s), found {len(value)}")
        for index, item in enumerate(value):
            shape(item, (where, index))

    return check


def object_of(shape: Shape) -> Shape:
    """An object whose every value has ``shape``."""

    def check(value: object, where: Where) -> None:
        OBJECT(value, where)
        assert isinstance(value, dict)
        for key, item in value.items():
            shape(item, (where, key))

    return check


@dataclass(frozen=True)
class Record:
    """An object with ``required`` keys, and ``optional`` ones checked where present."""

    required: Mapping[str, Shape]
    optional: Mapping[str, Shape] = field(default_factory=dict)

    def __call__(self, value: object, where: Where) -> None:
        OBJECT(value, where)
        assert isinstance(value, dict)
        for key, shape in self.required.items():
            if key not in value:
                raise _Mismatch((where, key), "missing")
            shape(value[key], (where, key))
        for key, shape in self.optional.items():
            if key in value:
                shape(value[key], (where, key))


STATUS = one_of(*(str(status) for status in Status))
METRICS = Record(
    {
        "differing_pixels": INTEGER,
        "differing_fraction": NUMBER,
        "coverage_mismatch": INTEGER,
        "max_color_error": INTEGER,
        "rms": NUMBER,
        "psnr": nullable(NUMBER),  # null: identical where compared (JSON has no infinity)
        "ssim": NUMBER,
        "max_depth_error": NUMBER,
    }
)
TOLERANCE = Record(
    {"color_threshold": INTEGER, "max_differing_pixels": INTEGER, "max_depth_error": NUMBER}
)
EXPLANATION = Record(
    {"text": TEXT},
    {
        "inputs_recorded": BOOLEAN,
        "inputs_changed": list_of(OBJECT),
        "provenance_changed": list_of(TEXT),
        "moved": TEXT,
        "cube_pixels": INTEGER,
        "marker_pixels": INTEGER,
    },
)
HASHES = Record({key: TEXT for key in ("color_sha256", "depth_sha256", "png_sha256", "exr_sha256")})
EVIDENCE = Record(
    {},
    {
        **{key: nullable(TEXT) for key in ("golden", "golden_depth", "actual", "actual_depth")},
        "diff": nullable(TEXT),
        "actual_hashes": nullable(HASHES),
    },
)
FRAME = Record(
    {
        "scene": TEXT,
        "frame": TEXT,
        "status": STATUS,
        "tolerance": TOLERANCE,
        "message": TEXT,
        "metrics": nullable(METRICS),
        "evidence": EVIDENCE,
    },
    {
        "fast_path": BOOLEAN,
        "update": nullable(TEXT),
        "explanation": nullable(EXPLANATION),
        "accept_command": TEXT,
        "inputs": nullable(OBJECT),
        "cross_rule": nullable(OBJECT),
    },
)
CHECK = Record(
    {
        "scene": TEXT,
        "first": TEXT,
        "second": TEXT,
        "expect": TEXT,
        "status": STATUS,
        "tolerance": TOLERANCE,
        "message": TEXT,
        "metrics": nullable(METRICS),
        "evidence": EVIDENCE,
    },
    {"identical": BOOLEAN, "rotation_gap_deg": nullable(NUMBER)},
)
SCENE = Record(
    {
        "scene": TEXT,
        "error": TEXT,
        "notes": list_of(TEXT),
        "frames": list_of(FRAME),
        "checks": list_of(CHECK),
    },
    {
        "script": TEXT,
        "status": one_of("pass", "fail", "error"),
        "updated": nullable(OBJECT),
        "removed": list_of(TEXT),
        "description": TEXT,
        "exempt": object_of(TEXT),
        "line": nullable(INTEGER),
    },
)
UNIT = Record({"scene": TEXT, "frames": list_of(TEXT, least=1)}, {"renders": INTEGER})
PLANNED_SCENE = Record(
    {"scene": TEXT, "script": TEXT, "frames": list_of(TEXT), "units": list_of(UNIT)}
)
WORK = Record(
    {
        "shard": nullable(TEXT),
        "out": TEXT,
        "goldens_sha256": TEXT,
        "plan": list_of(PLANNED_SCENE),
        "units": list_of(TEXT),
        "failures": list_of(TEXT),
    }
)
DOCUMENT = Record(
    {
        "command": TEXT,
        "exit_code": INTEGER,
        "provenance": nullable(object_of(TEXT)),
        "scenes": list_of(SCENE),
    },
    {
        "summary": OBJECT,
        "work": nullable(WORK),
        "shards": list_of(OBJECT),
    },
)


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
    try:
        DOCUMENT(document, ())
    except _Mismatch as exc:
        raise ResultsInvalid(f"{path}: not a results file this harness can read ({exc})") from None

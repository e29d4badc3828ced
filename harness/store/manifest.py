"""The one parser of ``manifest.json``, and the shape it enforces.

:func:`parse_manifest` reads a manifest as :func:`harness.files.json_files.read_json` does
(a size cap, only a regular file, UTF-8, JSON) and checks it against
``harness/schemas/manifest.schema.json`` (:mod:`harness.schemas`) before any of it is used.
Each violation is a :class:`ManifestInvalid` naming the key at fault; the caller makes it
that scene's error, which ``harness update`` repairs by writing a new manifest.  Keys the
schema does not declare are ignored (a newer harness may add some).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from harness import schemas
from harness.errors import HarnessError
from harness.files.json_files import JsonFileError, json_kind, read_json

SCHEMA_VERSION = 1  # the schema's "schema" (tests/test_schemas.py keeps them equal)
MAX_MANIFEST_BYTES = 64 * 2**20


class ManifestInvalid(HarnessError):
    """A manifest cannot be read, is not JSON, or does not follow the schema."""


def parse_manifest(path: Path, scene: str) -> dict[str, Any]:
    """The manifest of ``scene`` at ``path`` as a document that follows the schema."""
    try:
        document = read_json(path, MAX_MANIFEST_BYTES)
    except JsonFileError as exc:
        raise ManifestInvalid(str(exc)) from None
    except HarnessError as exc:  # not a regular file, too large
        raise ManifestInvalid(str(exc).removeprefix(f"{path}: ")) from None
    validate_manifest(document, scene)
    assert isinstance(document, dict)  # as validated
    return document


def validate_manifest(document: object, scene: str) -> None:
    """Raise :class:`ManifestInvalid` unless ``document`` follows the schema for ``scene``."""
    if not isinstance(document, dict):
        raise ManifestInvalid(f"expected a JSON object, found {json_kind(document)}")
    if problem := schemas.problem("manifest", document):
        raise ManifestInvalid(problem)
    if document["scene"] != scene:
        raise ManifestInvalid(f"scene: is {document['scene']!r}, the folder is {scene!r}")

"""The declared shape of ``manifest.json``, and the one parser that enforces it.

A manifest is committed data: anything may be in the file.  :func:`parse_manifest`
reads it as :func:`harness.files.json_files.read_json` does (a size cap, only a
regular file, UTF-8, JSON, every failure a one-line reason), and checks it
against :data:`SCHEMA` and :data:`ENTRY_SCHEMA` before any of it is used.
Each violation is a :class:`ManifestInvalid` naming the key at fault; the
caller makes it that scene's error, which ``harness update`` repairs by
writing a new manifest.
Keys the schema does not declare are ignored (a newer harness may add some).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness.errors import HarnessError, SceneError
from harness.files.json_files import JsonFileError, json_kind, read_json
from harness.scene.names import check_name

SCHEMA_VERSION = 1
MAX_MANIFEST_BYTES = 64 * 2**20

_SHA256 = re.compile(r"[0-9a-f]{64}")


class ManifestInvalid(HarnessError):
    """A manifest cannot be read, is not JSON, or does not follow the schema."""


def _is_sha256(value: object) -> bool:
    return isinstance(value, str) and bool(_SHA256.fullmatch(value))


def _is_object(value: object) -> bool:
    return isinstance(value, dict) and all(isinstance(k, str) for k in value)


def _is_text_object(value: object) -> bool:
    return (
        isinstance(value, dict)
        and _is_object(value)
        and all(isinstance(v, str) for v in value.values())
    )


def _is_number_object(value: object) -> bool:
    return (
        isinstance(value, dict)
        and _is_object(value)
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value.values())
    )


Rule = tuple[Callable[[object], bool], str]

SCHEMA: dict[str, Rule] = {
    "schema": (lambda v: v == SCHEMA_VERSION, f"the number {SCHEMA_VERSION}"),
    "scene": (lambda v: isinstance(v, str), "a string"),
    "tolerance": (_is_number_object, "an object of numbers"),
    "provenance": (_is_text_object, "an object of strings"),
    "frames": (_is_object, "an object of frame entries"),
}
ENTRY_SCHEMA: dict[str, Rule] = {
    "color_sha256": (_is_sha256, "a SHA-256 in hex"),
    "depth_sha256": (_is_sha256, "a SHA-256 in hex"),
    "png_sha256": (_is_sha256, "a SHA-256 in hex"),
    "exr_sha256": (_is_sha256, "a SHA-256 in hex"),
    "inputs": (_is_object, "an object"),
}
OPTIONAL_ENTRY_SCHEMA: dict[str, Rule] = {
    "audit": (_is_object, "an object"),  # written since the audit (issue #8)
}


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
    if not _is_object(document):
        raise ManifestInvalid(f"expected a JSON object, found {json_kind(document)}")
    assert isinstance(document, dict)
    _check(document, SCHEMA, "")
    if document["scene"] != scene:
        raise ManifestInvalid(f"scene: is {document['scene']!r}, the folder is {scene!r}")
    for frame, entry in document["frames"].items():
        try:
            check_name("frame", frame)
        except SceneError as exc:
            raise ManifestInvalid(f"frames: {exc}") from None
        if not _is_object(entry):
            raise ManifestInvalid(f"frames.{frame}: expected an object, found {json_kind(entry)}")
        _check(entry, ENTRY_SCHEMA, f"frames.{frame}.")
        _check(entry, OPTIONAL_ENTRY_SCHEMA, f"frames.{frame}.", required=False)


def _check(
    document: dict[str, Any], schema: dict[str, Rule], prefix: str, *, required: bool = True
) -> None:
    for key, (valid, expected) in schema.items():
        if key not in document:
            if not required:
                continue
            raise ManifestInvalid(f"{prefix}{key}: missing")
        if not valid(document[key]):
            found = json_kind(document[key])
            raise ManifestInvalid(f"{prefix}{key}: expected {expected}, found {found}")

"""harness.store.manifest: anything but a manifest of the declared shape is refused by name."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from harness.store.manifest import ManifestInvalid, parse_manifest, validate_manifest

SHA = "0" * 64
ENTRY = {"color_sha256": SHA, "depth_sha256": SHA, "png_sha256": SHA, "exr_sha256": SHA,
         "inputs": {"kind": "pose"}}  # fmt: skip
GOOD: dict[str, Any] = {
    "schema": 1,
    "scene": "spin",
    "tolerance": {"color_threshold": 8, "max_depth_error": 1e-4},
    "provenance": {"backend": "osmesa"},
    "frames": {"a000": ENTRY},
}


def test_a_good_manifest_passes_and_unknown_keys_are_ignored() -> None:
    validate_manifest(GOOD, "spin")
    validate_manifest({**GOOD, "audit": {"by": "someone"}}, "spin")


@pytest.mark.parametrize(
    ("document", "message"),
    [
        ([], "expected a JSON object, found an array"),
        ({**GOOD, "schema": 2}, "schema: expected the number 1, found a number"),
        ({**GOOD, "scene": "other"}, "scene: is 'other', the folder is 'spin'"),
        ({**GOOD, "provenance": []}, "provenance: expected an object of strings, found an array"),
        ({**GOOD, "tolerance": []}, "tolerance: expected an object of numbers, found an array"),
        ({**GOOD, "tolerance": {"x": True}}, "tolerance.x: expected a number, found true"),
        ({**GOOD, "frames": {"../up": ENTRY}},
         "frames: expected a frame name (1-64 characters of a-z, 0-9, '_' and '-', starting "
         "with a letter or digit), found the string '../up'"),
        ({**GOOD, "frames": {"a\n": ENTRY}}, "frames: expected a frame name"),
        ({**GOOD, "frames": {"a": {**ENTRY, "png_sha256": SHA + "\n"}}},
         "frames.a.png_sha256: expected a SHA-256 in hex, found a string"),
        ({**GOOD, "frames": {"a": 5}}, "frames.a: expected an object, found a number"),
        ({**GOOD, "frames": {"a": {**ENTRY, "png_sha256": 5}}},
         "frames.a.png_sha256: expected a SHA-256 in hex, found a number"),
        ({k: v for k, v in GOOD.items() if k != "frames"}, "frames: missing"),
    ],
)  # fmt: skip
def test_each_violation_names_the_key(document: object, message: str) -> None:
    with pytest.raises(ManifestInvalid, match=re.escape(message)):
        validate_manifest(document, "spin")


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"[" * 100_000 + b"]" * 100_000, "nested too deep"),
        (b"\xff\xfe\x00binary", "not UTF-8 text"),
        (b"{not json", "not JSON"),
    ],
)
def test_files_that_are_not_json_are_refused_in_one_line(
    tmp_path: Path, content: bytes, message: str
) -> None:
    path = tmp_path / "manifest.json"
    path.write_bytes(content)
    with pytest.raises(ManifestInvalid, match=message):
        parse_manifest(path, "spin")


def test_a_manifest_that_is_a_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "manifest.json").mkdir()
    with pytest.raises(ManifestInvalid, match="is a folder"):
        parse_manifest(tmp_path / "manifest.json", "spin")
    (tmp_path / "good.json").write_text(json.dumps(GOOD))
    assert parse_manifest(tmp_path / "good.json", "spin") == GOOD

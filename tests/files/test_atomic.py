"""harness.files.atomic: a reader sees the old file or the new one, never a mix or a half."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.files.atomic import STAGED_PATTERN, staged_path, write_text_atomically


def test_staged_name_is_hidden_beside_the_file_and_keeps_its_extension(tmp_path: Path) -> None:
    staged = staged_path(tmp_path / "a.depth.exr")
    assert staged == tmp_path / ".staged-a.depth.exr"
    assert staged.suffix == ".exr"
    assert staged.match(STAGED_PATTERN)


def test_writes_a_new_file_and_replaces_an_old_one(tmp_path: Path) -> None:
    path = tmp_path / "manifest.json"
    write_text_atomically(path, "first ✓\n")
    assert path.read_text(encoding="utf-8") == "first ✓\n"
    write_text_atomically(path, "second\n")
    assert path.read_text(encoding="utf-8") == "second\n"
    assert [p.name for p in tmp_path.iterdir()] == ["manifest.json"]


def test_a_write_that_fails_leaves_the_old_file_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "manifest.json"
    path.write_text("old\n", encoding="utf-8")

    def interrupted(self: Path, target: Path) -> Path:
        raise OSError("disk gone")

    monkeypatch.setattr(Path, "replace", interrupted)
    with pytest.raises(OSError, match="disk gone"):
        write_text_atomically(path, "new\n")
    assert path.read_text(encoding="utf-8") == "old\n"
    # what is left behind carries the one staged name, which the golden store cleans up
    assert [p.name for p in tmp_path.glob(STAGED_PATTERN)] == [".staged-manifest.json"]

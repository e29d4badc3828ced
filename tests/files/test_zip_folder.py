"""harness.files.zip_folder: a CI artifact's zip unpacked only when every member is safe."""

from __future__ import annotations

import stat
import zipfile
from pathlib import Path

import pytest

from harness.files import zip_folder
from harness.files.zip_folder import ZipRefused, is_zip, unpacked


def artifact(tmp_path: Path, members: dict[str, bytes]) -> Path:
    """A zip of a folder's contents, as ``actions/upload-artifact`` makes one."""
    path = tmp_path / "run.zip"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def test_a_folders_contents_unpack_as_they_were(tmp_path: Path) -> None:
    path = artifact(tmp_path, {"results.json": b"{}", "spin/a.actual.png": b"png"})
    assert is_zip(path)
    assert not is_zip(tmp_path)
    with unpacked(path) as folder:
        assert (folder / "results.json").read_bytes() == b"{}"
        assert (folder / "spin" / "a.actual.png").read_bytes() == b"png"
    assert not folder.exists()  # removed after the block


def hostile(path: Path, name: str, data: bytes = b"x", *, mode: int = 0) -> None:
    with zipfile.ZipFile(path, "a") as archive:
        info = zipfile.ZipInfo(name)
        info.external_attr = mode << 16
        archive.writestr(info, data)


@pytest.mark.parametrize(
    ("name", "mode", "problem"),
    [
        ("../escape.png", 0, r"'\.\./escape\.png' leaves the folder"),
        ("spin/../../escape.png", 0, "leaves the folder"),
        ("/etc/passwd", 0, "has an absolute name"),
        ("C:/windows.png", 0, "has an absolute name"),
        ("spin\\a.png", 0, "has an absolute name"),
        ("spin/link.png", stat.S_IFLNK | 0o777, "is a symbolic link"),
        ("spin/fifo", stat.S_IFIFO | 0o644, "is not a regular file"),
        ("spin/new\nline.png", 0, "holds a control character"),
        ("results.json", 0, "'results.json' is named twice"),
    ],
)
def test_a_hostile_member_refuses_the_whole_zip_in_one_line(
    tmp_path: Path, name: str, mode: int, problem: str
) -> None:
    path = artifact(tmp_path, {"results.json": b"{}"})
    with pytest.warns(UserWarning, match="Duplicate") if name == "results.json" else _nothing():
        hostile(path, name, mode=mode)
    before = set(tmp_path.parent.iterdir())
    with pytest.raises(ZipRefused, match=problem) as refused, unpacked(path):
        pytest.fail("a hostile zip was unpacked")
    assert str(path) in str(refused.value)
    assert "\n" not in str(refused.value)
    assert set(tmp_path.parent.iterdir()) == before  # nothing written beside it


def test_a_decompression_bomb_is_refused_before_it_inflates(tmp_path: Path) -> None:
    path = artifact(tmp_path, {"results.json": b"{}", "spin/bomb.png": bytes(10 << 20)})
    with pytest.raises(ZipRefused, match=r"'spin/bomb\.png' inflates 10485760 bytes from"):
        _unpack(path)


def test_a_member_over_the_size_cap_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(zip_folder, "MAX_MEMBER_BYTES", 1000)
    path = artifact(tmp_path, {"big.png": bytes(range(256)) * 8})
    with pytest.raises(ZipRefused, match=r"'big\.png' inflates to 2048 bytes, over the cap"):
        _unpack(path)


def test_a_file_that_is_not_a_zip_is_refused_in_one_line(tmp_path: Path) -> None:
    path = artifact(tmp_path, {"results.json": b"{}"})
    path.write_bytes(path.read_bytes()[:30])
    with pytest.raises(ZipRefused, match="not a readable zip"), unpacked(path):
        pass


def _unpack(path: Path) -> None:
    with unpacked(path):
        pass


class _nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None

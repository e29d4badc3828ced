"""harness.files.image_files: OpenImageIO round trips and named errors."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from harness.errors import ImageFileError
from harness.files.image_files import (
    check_image_file,
    is_lfs_pointer,
    read_exr,
    read_png,
    write_exr,
    write_png,
)


def test_png_round_trip_keeps_the_pixels_and_writes_nothing_else(tmp_path: Path) -> None:
    color = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)
    write_png(tmp_path / "a.png", color)
    assert np.array_equal(read_png(tmp_path / "a.png"), color)
    data = (tmp_path / "a.png").read_bytes()
    for chunk in (b"tEXt", b"zTXt", b"iTXt", b"tIME"):  # no text, no time stamp
        assert chunk not in data


def test_exr_round_trip_is_exact(tmp_path: Path) -> None:
    depth = np.random.default_rng(1).uniform(0, 10, (6, 4)).astype(np.float32)
    write_exr(tmp_path / "d.exr", depth)
    assert np.array_equal(read_exr(tmp_path / "d.exr"), depth)


def test_truncated_png_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "t.png"
    write_png(path, np.zeros((16, 16, 3), np.uint8))
    path.write_bytes(path.read_bytes()[:50])
    with pytest.raises(ImageFileError, match=str(path)):
        read_png(path)


def test_missing_file_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(ImageFileError, match=r"none\.png: no such file"):
        read_png(tmp_path / "none.png")


def test_wrong_channel_counts_are_refused(tmp_path: Path) -> None:
    write_png(tmp_path / "rgba.png", np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(ImageFileError, match="expected 3 channels"):
        read_png(tmp_path / "rgba.png")
    write_png(tmp_path / "rgb.exr", np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(ImageFileError, match="expected 1 depth channel"):
        read_exr(tmp_path / "rgb.exr")


def test_unknown_format_cannot_be_written(tmp_path: Path) -> None:
    with pytest.raises(ImageFileError, match="cannot write this format"):
        write_png(tmp_path / "a.nope", np.zeros((4, 4, 3), np.uint8))


def test_exr_carries_no_time_stamp(tmp_path: Path) -> None:
    """OpenImageIO stamps the time into an EXR header unless told not to."""
    import OpenImageIO as oiio

    write_exr(tmp_path / "d.exr", np.ones((4, 4), np.float32))
    image = oiio.ImageInput.open(str(tmp_path / "d.exr"))
    assert image is not None
    names = [a.name for a in image.spec().extra_attribs]
    image.close()
    assert "DateTime" not in names
    assert "capDate" not in names
    assert b"capDate" not in (tmp_path / "d.exr").read_bytes()


def test_same_pixels_give_the_same_bytes(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    depth = rng.uniform(0, 10, (32, 32)).astype(np.float32)
    color = rng.integers(0, 256, (32, 32, 3), dtype=np.uint8)
    for name in ("first", "second"):
        write_exr(tmp_path / f"{name}.exr", depth)
        write_png(tmp_path / f"{name}.png", color)
    assert (tmp_path / "first.exr").read_bytes() == (tmp_path / "second.exr").read_bytes()
    assert (tmp_path / "first.png").read_bytes() == (tmp_path / "second.png").read_bytes()


def test_a_decompression_bomb_is_refused_from_its_header(tmp_path: Path) -> None:
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = struct.pack(">I", zlib.crc32(kind + data))
        return struct.pack(">I", len(data)) + kind + data + crc

    rows = zlib.compress(b"\0" * (1 + 3 * 20000) * 64)  # the first rows of a black image
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(  # 1.1 MB whose header declares 20000x20000 RGB (1.2 GB decoded)
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", 20000, 20000, 8, 2, 0, 0, 0))
        + chunk(b"prVt", bytes(1_100_000))  # an ancillary chunk that readers skip
        + chunk(b"IDAT", rows)
        + chunk(b"IEND", b"")
    )
    with pytest.raises(ImageFileError, match=r"bomb\.png: declares 20000x20000 pixels"):
        read_png(bomb)  # from the header alone: decoding it would take 1.2 GB


def test_size_and_channels_are_checked_before_decoding(tmp_path: Path) -> None:
    write_png(tmp_path / "a.png", np.zeros((16, 32, 3), np.uint8))
    with pytest.raises(ImageFileError, match=r"a\.png: golden is 32x16, the scene renders 16x16"):
        read_png(tmp_path / "a.png", size=(16, 16))
    write_exr(tmp_path / "d.exr", np.zeros((16, 16), np.float32))
    with pytest.raises(ImageFileError, match=r"d\.exr: expected 3 channels \(RGB\), found 1"):
        read_png(tmp_path / "d.exr")


def test_a_fifo_or_a_link_to_a_device_is_refused_at_once(tmp_path: Path) -> None:
    import os

    os.mkfifo(tmp_path / "fifo.png")
    with pytest.raises(ImageFileError, match="is a FIFO, not a regular file"):
        read_png(tmp_path / "fifo.png")
    (tmp_path / "zero.exr").symlink_to("/dev/zero")
    with pytest.raises(ImageFileError, match="is a character device"):
        read_exr(tmp_path / "zero.exr")


def test_libpng_prints_nothing_of_its_own(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "t.png"
    write_png(path, np.random.default_rng(0).integers(0, 256, (64, 64, 3), dtype=np.uint8))
    data = path.read_bytes()
    start = data.index(b"IDAT")
    path.write_bytes(data[: start + 20] + bytes(50) + data[start + 70 :])
    with pytest.raises(ImageFileError, match="corrupt or truncated"):
        read_png(path)
    assert capfd.readouterr().err == ""


LFS_POINTER = (
    "version https://git-lfs.github.com/spec/v1\n"
    "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    "size 12345\n"
)  # what a clone without `git lfs pull` holds in place of the image


@pytest.mark.parametrize("read", [read_png, read_exr])
def test_a_git_lfs_pointer_is_named_as_one_in_one_line(
    tmp_path: Path, read: Callable[[Path], object]
) -> None:
    path = tmp_path / "inside_030.png"
    path.write_text(LFS_POINTER)
    with pytest.raises(ImageFileError) as raised:
        read(path)
    assert str(raised.value) == (
        f"{path} is a Git LFS pointer, not an image: fetch it with `git lfs pull`"
    )
    assert is_lfs_pointer(path)


def test_a_file_merely_mentioning_lfs_is_not_taken_for_a_pointer(tmp_path: Path) -> None:
    path = tmp_path / "a.png"
    path.write_text("not an image; " + LFS_POINTER)
    with pytest.raises(ImageFileError, match="cannot be read as an image"):
        read_png(path)
    check_image_file(path)  # a regular file that may be an image: the decoder decides
    assert not is_lfs_pointer(path)
    assert not is_lfs_pointer(tmp_path / "missing.png")

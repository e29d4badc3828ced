"""harness.quick_png: the files it writes decode, by an independent reader, to the same pixels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.files.image_files import read_png
from harness.quick_png import png_bytes, write_quick_png


@pytest.mark.parametrize("shape", [(1, 1, 3), (7, 5, 3), (64, 256, 3)])
def test_pixels_read_back_exactly_by_openimageio(tmp_path: Path, shape: tuple[int, ...]) -> None:
    pixels = np.random.default_rng(11).integers(0, 256, size=shape, dtype=np.uint8)
    path = tmp_path / "deep" / "picture.png"
    write_quick_png(path, pixels)
    back, metadata = read_png(path)
    np.testing.assert_array_equal(back, pixels)
    assert metadata == {}
    assert path.read_bytes() == png_bytes(pixels)


def test_a_flipped_view_is_written_as_its_rows_read(tmp_path: Path) -> None:
    pixels = np.arange(4 * 3 * 3, dtype=np.uint8).reshape(4, 3, 3)[::-1]  # as pyrender hands back
    write_quick_png(tmp_path / "flipped.png", pixels)
    np.testing.assert_array_equal(read_png(tmp_path / "flipped.png")[0], pixels)


def test_anything_but_rgb_is_refused() -> None:
    with pytest.raises(ValueError, match=r"expected \(H, W, 3\) RGB"):
        png_bytes(np.zeros((2, 2, 4), dtype=np.uint8))


def test_a_frame_sized_flat_picture_is_a_standard_zlib_stream(tmp_path: Path) -> None:
    """A 1024² picture, flat as a render's background with a block of noise: the IDAT
    chunk inflates with the standard library's zlib to the rows, each led by filter 0."""
    import struct
    import zlib

    pixels = np.full((1024, 1024, 3), 30, dtype=np.uint8)
    pixels[300:700, 200:900] = np.random.default_rng(12).integers(0, 256, size=(400, 700, 3))
    data = png_bytes(pixels)
    (length,) = struct.unpack(">I", data[33:37])
    assert data[37:41] == b"IDAT"
    rows = np.frombuffer(zlib.decompress(data[41 : 41 + length]), dtype=np.uint8)
    rows = rows.reshape(1024, 1 + 1024 * 3)
    assert not rows[:, 0].any()
    np.testing.assert_array_equal(rows[:, 1:].reshape(pixels.shape), pixels)
    write_quick_png(tmp_path / "frame.png", pixels)
    np.testing.assert_array_equal(read_png(tmp_path / "frame.png")[0], pixels)

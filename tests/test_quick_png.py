"""harness.quick_png: the files it writes decode, by an independent reader, to the same pixels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.image_files import read_png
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

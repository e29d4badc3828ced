"""The report's image files: what it writes reads back exactly; what it cannot read is None."""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

from harness.results.report.files import (
    data_uri,
    png_bytes,
    png_size,
    read_depth,
    read_rgb,
    write_rgb,
)


def test_a_written_picture_reads_back_pixel_for_pixel(tmp_path: Path) -> None:
    rng = np.random.default_rng(6)
    pixels = rng.integers(0, 256, size=(7, 5, 3), dtype=np.uint8)
    path = tmp_path / "deep" / "picture.png"
    write_rgb(path, pixels)
    back = read_rgb(path)  # decoded by OpenImageIO, an independent reader
    assert back is not None
    assert back.dtype == np.uint8
    np.testing.assert_array_equal(back, pixels)
    assert path.read_bytes() == png_bytes(pixels)


def test_files_that_are_absent_or_not_images_read_as_none(tmp_path: Path) -> None:
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not a png")
    assert read_rgb(tmp_path / "absent.png") is None
    assert read_rgb(junk) is None
    assert read_depth(tmp_path / "absent.exr") is None
    rgb = tmp_path / "rgb.png"
    write_rgb(rgb, np.zeros((2, 2, 3), dtype=np.uint8))
    assert read_depth(rgb) is None  # three channels are not a depth image


def test_a_data_uri_carries_the_file_bytes(tmp_path: Path) -> None:
    path = tmp_path / "p.png"
    write_rgb(path, np.zeros((1, 1, 3), dtype=np.uint8))
    kind, payload = data_uri(path).split(",", 1)
    assert kind == "data:image/png;base64"
    assert base64.b64decode(payload) == path.read_bytes()


def test_the_size_of_a_png_comes_from_its_header(tmp_path: Path) -> None:
    path = tmp_path / "wide.png"
    write_rgb(path, np.zeros((3, 7, 3), dtype=np.uint8))
    assert png_size(path) == (7, 3)
    (tmp_path / "junk.png").write_bytes(b"\x89PNG but not really")
    assert png_size(tmp_path / "junk.png") is None
    assert png_size(tmp_path / "absent.png") is None

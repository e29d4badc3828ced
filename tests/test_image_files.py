"""harness.image_files: OpenImageIO round trips and named errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.errors import ImageFileError
from harness.image_files import read_exr, read_png, write_exr, write_png


def test_png_round_trip_keeps_pixels_and_metadata(tmp_path: Path) -> None:
    color = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)
    write_png(tmp_path / "a.png", color, {"scene": "spin", "inputs": '{"angle": 30}'})
    pixels, metadata = read_png(tmp_path / "a.png")
    assert np.array_equal(pixels, color)
    assert metadata == {"scene": "spin", "inputs": '{"angle": 30}'}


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
        write_png(tmp_path / f"{name}.png", color, {"scene": "spin"})
    assert (tmp_path / "first.exr").read_bytes() == (tmp_path / "second.exr").read_bytes()
    assert (tmp_path / "first.png").read_bytes() == (tmp_path / "second.png").read_bytes()

"""Differing pixels, their clusters and the depth picture, against values known by construction
and against the metrics ``check`` itself recorded."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from harness.results.report.files import read_depth, read_rgb
from harness.results.report.pixels import (
    MIN_TINT,
    Cluster,
    clusters,
    depth_difference_colours,
    differing_mask,
)
from tests.report_project import failing_run


def test_a_pixel_differs_when_a_channel_is_off_by_more_than_the_threshold() -> None:
    expected = np.zeros((2, 3, 3), dtype=np.uint8)
    actual = expected.copy()
    actual[0, 0, 1] = 8  # at the threshold: alike
    actual[0, 1, 2] = 9  # above it
    actual[1, 2] = (200, 0, 0)
    mask = differing_mask(expected, actual, 8)
    assert mask.tolist() == [[False, True, False], [False, False, True]]


def test_coverage_counts_only_when_both_depths_are_given() -> None:
    colour = np.zeros((1, 2, 3), dtype=np.uint8)
    covered = np.array([[1.0, 0.0]], dtype=np.float32)
    empty = np.zeros((1, 2), dtype=np.float32)
    assert not differing_mask(colour, colour, 0).any()
    assert differing_mask(colour, colour, 0, (covered, empty)).tolist() == [[True, False]]


def test_sizes_must_match() -> None:
    with pytest.raises(ValueError, match="sizes differ"):
        differing_mask(np.zeros((2, 2, 3), np.uint8), np.zeros((2, 3, 3), np.uint8), 0)


def test_clusters_are_eight_connected_and_largest_first() -> None:
    mask = np.zeros((10, 10), dtype=bool)
    mask[1:3, 1:4] = True  # 6 pixels
    mask[6, 6] = mask[7, 7] = True  # diagonal neighbours: one cluster of 2
    mask[9, 0] = True
    assert clusters(mask) == [
        Cluster(top=1, left=1, bottom=3, right=4, pixels=6),
        Cluster(top=6, left=6, bottom=8, right=8, pixels=2),
        Cluster(top=9, left=0, bottom=10, right=1, pixels=1),
    ]
    assert clusters(np.zeros((4, 4), dtype=bool)) == []


def test_depth_colours_show_sign_and_size_on_a_log_scale_past_the_tolerance() -> None:
    midway = 1 + math.sqrt(0.01 * 0.5)  # halfway from the tolerance to the largest, in log
    expected = np.array([[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0]], dtype=np.float32)
    actual = np.array([[1.0, 1.5, 0.5, 1.005, midway, 0.0, 0.0]], dtype=np.float32)
    picture, largest = depth_difference_colours(expected, actual, 0.01)
    assert largest == 0.5
    tint = int(255 * (1 - (MIN_TINT + (1 - MIN_TINT) * 0.5)))
    assert picture[0].tolist() == [
        [255, 255, 255],  # same depth
        [255, 0, 0],  # farther by the most
        [0, 0, 255],  # nearer by the most
        [255, 255, 255],  # within tolerance
        [255, tint, tint],  # farther, halfway on the log scale
        [255, 0, 255],  # covered in one only
        [0, 0, 0],  # empty in both
    ]


def test_the_mask_counts_what_check_counted(tmp_path: Path) -> None:
    project = failing_run(tmp_path)
    results = json.loads((project.out / "results.json").read_text())
    frames = {f["frame"]: f for s in results["scenes"] for f in s["frames"]}
    for name in ("a040", "a090"):
        record = frames[name]
        expected = read_rgb(project.golden / "tiny" / f"{name}.png")
        actual = read_rgb(project.out / "tiny" / f"{name}.actual.png")
        depths = (
            read_depth(project.golden / "tiny" / f"{name}.depth.exr"),
            read_depth(project.out / "tiny" / f"{name}.actual.depth.exr"),
        )
        assert expected is not None
        assert actual is not None
        assert depths[0] is not None
        assert depths[1] is not None
        mask = differing_mask(
            expected, actual, record["tolerance"]["color_threshold"], (depths[0], depths[1])
        )
        assert int(mask.sum()) == record["metrics"]["differing_pixels"] > 0
        assert sum(c.pixels for c in clusters(mask)) == mask.sum()


def test_depth_colours_land_where_the_geometry_is() -> None:
    expected = np.zeros((5, 6), dtype=np.float32)
    expected[1:3, 2:4] = 1.0
    actual = expected.copy()
    actual[2, 3] = 1.5  # farther
    actual[4, 0] = 2.0  # covered in the actual only
    picture, largest = depth_difference_colours(expected, actual, 1e-4)
    assert largest == 0.5
    colours = {tuple(int(v) for v in picture[y, x]) for y in range(5) for x in range(6)}
    assert colours == {(0, 0, 0), (255, 255, 255), (255, 0, 0), (255, 0, 255)}
    assert picture[2, 3].tolist() == [255, 0, 0]
    assert picture[4, 0].tolist() == [255, 0, 255]
    assert (picture[1:3, 2:4].reshape(-1, 3).tolist()) == [[255] * 3] * 3 + [[255, 0, 0]]
    empty = np.zeros((2, 2), dtype=np.float32)
    assert depth_difference_colours(empty, empty, 1e-4)[0].max() == 0

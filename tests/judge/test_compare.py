"""harness.judge.compare: the metrics against their definitions, and the verdict rule."""

from __future__ import annotations

import json
import math
from collections.abc import Callable

import numpy as np
import pytest

from harness.judge.compare import (
    Metrics,
    changed_box,
    classify,
    compare,
    diff_image,
    peak_signal_noise_ratio_where_changed,
    structural_similarity_where_changed,
)
from harness.render.image import RenderedImage
from harness.scene.tolerance import Tolerance


def frame(seed: int = 0, size: int = 32) -> RenderedImage:
    rng = np.random.default_rng(seed)
    color = rng.integers(0, 256, size=(size, size, 3), dtype=np.uint8)
    depth = rng.uniform(5.0, 9.0, size=(size, size)).astype(np.float32)
    depth[:4] = 0.0  # background rows
    return RenderedImage(color=color, depth=depth)


def edited(
    image: RenderedImage,
    *,
    color: dict[tuple[int, int], int] | None = None,
    depth: dict[tuple[int, int], float] | None = None,
) -> RenderedImage:
    c, d = image.color.copy(), image.depth.copy()
    for (y, x), delta in (color or {}).items():
        c[y, x, 0] = np.uint8((int(c[y, x, 0]) + delta) % 256)
    for (y, x), value in (depth or {}).items():
        d[y, x] = value
    return RenderedImage(color=c, depth=d)


def test_identical_frames_pass_with_perfect_scores() -> None:
    a = frame()
    result = compare(a, frame(), Tolerance())
    assert result.passed
    assert result.reasons == ()
    m = result.metrics
    assert (m.differing_pixels, m.max_color_error, m.max_depth_error, m.rms) == (0, 0, 0.0, 0.0)
    assert math.isinf(m.psnr)
    assert m.ssim == 1.0
    assert m.to_dict()["psnr"] is None


def test_metrics_read_back_from_json_are_the_metrics_written() -> None:
    a = frame()
    for other in (frame(), edited(a, color={(10, 10): 90}, depth={(3, 4): 0.5})):
        metrics = compare(other, a, Tolerance()).metrics
        assert Metrics.from_dict(json.loads(json.dumps(metrics.to_dict()))) == metrics


def test_one_channel_over_threshold_is_a_differing_pixel() -> None:
    a = frame()
    b = edited(a, color={(10, 10): 9})
    strict = compare(b, a, Tolerance(color_threshold=8))
    assert not strict.passed
    assert strict.metrics.differing_pixels == 1
    assert "1 pixel differs (> 0)" in strict.reasons[0]
    assert compare(b, a, Tolerance(color_threshold=8, max_differing_pixels=1)).passed
    assert compare(edited(a, color={(10, 10): 8}), a, Tolerance(color_threshold=8)).passed


def test_rms_and_psnr_match_their_definitions() -> None:
    a, b = frame(1), frame(2)
    m = compare(a, b, Tolerance()).metrics
    mse = np.mean((a.color.astype(float) - b.color.astype(float)) ** 2)
    assert m.rms == pytest.approx(math.sqrt(mse))
    assert m.psnr == pytest.approx(10 * math.log10(255**2 / mse))  # PSNR's definition
    assert abs(m.ssim) < 0.1  # unrelated noise images are uncorrelated


def test_coverage_change_counts_as_differing() -> None:
    a = frame()
    b = edited(a, depth={(2, 3): 7.0})  # geometry where a has background
    m = compare(b, a, Tolerance()).metrics
    assert m.coverage_mismatch == 1
    assert m.differing_pixels == 1


def test_depth_alone_fails_a_frame() -> None:
    """A 0.1° error can keep colours within threshold but always moves depth."""
    a = frame()
    b = edited(a, depth={(20, 20): float(a.depth[20, 20]) + 2e-4})
    result = compare(b, a, Tolerance(max_depth_error=1e-4))
    assert not result.passed
    assert result.metrics.differing_pixels == 0
    assert result.metrics.max_depth_error == pytest.approx(2e-4, rel=0.05)  # float32 depth
    assert "depth differs by" in result.reasons[0]


def test_sizes_must_match() -> None:
    with pytest.raises(ValueError, match="image sizes differ"):
        compare(frame(size=32), frame(size=16), Tolerance())


def test_diff_image_marks_colour_and_depth_differences() -> None:
    a = frame()
    b = edited(a, color={(10, 10): 100}, depth={(20, 20): float(a.depth[20, 20]) + 1.0})
    picture = diff_image(b, a, Tolerance())
    assert tuple(picture[10, 10]) == (255, 0, 255)
    assert tuple(picture[20, 20]) == (0, 255, 255)
    assert picture[25, 25].max() <= 90  # everything else dimmed grey
    assert picture[25, 25, 0] == picture[25, 25, 1] == picture[25, 25, 2]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Tolerance(color_threshold=300), "color_threshold"),
        (lambda: Tolerance(max_differing_pixels=-1), "max_differing_pixels"),
        (lambda: Tolerance(max_depth_error=float("nan")), "max_depth_error"),
    ],
)
def test_tolerance_rejects_nonsense(make: Callable[[], Tolerance], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        make()


def test_rendered_image_checks_its_arrays() -> None:
    with pytest.raises(ValueError, match="color"):
        RenderedImage(color=np.zeros((4, 4, 4), np.uint8), depth=np.zeros((4, 4), np.float32))
    with pytest.raises(ValueError, match="depth"):
        RenderedImage(color=np.zeros((4, 4, 3), np.uint8), depth=np.zeros((4, 4), np.float64))


@pytest.mark.parametrize(
    "changes",
    [
        [(100, 120)],  # one pixel in the middle
        [(0, 0)],  # in a corner, where skimage reflects
        [(2, 250), (250, 3)],  # far apart, near the border
        [(y, x) for y in range(60, 130, 3) for x in range(80, 170, 5)],  # a large patch
    ],
)
def test_metrics_where_changed_equal_skimage_on_the_whole_image(
    changes: list[tuple[int, int]],
) -> None:
    from skimage.metrics import peak_signal_noise_ratio, structural_similarity

    rng = np.random.default_rng(3)
    first = (rng.integers(0, 40, size=(256, 256, 3)) + 100).astype(np.uint8)
    second = first.copy()
    for y, x in changes:
        second[y, x] = rng.integers(0, 256, size=3)
    box = changed_box(first, second)
    expected = structural_similarity(first, second, channel_axis=-1, data_range=255)
    got = structural_similarity_where_changed(first, second, box)
    assert got == pytest.approx(expected, abs=1e-12)
    assert got < 1.0
    psnr = peak_signal_noise_ratio(first, second, data_range=255)
    assert peak_signal_noise_ratio_where_changed(first, second, box) == pytest.approx(
        psnr, rel=1e-12
    )


@pytest.mark.parametrize(
    ("height", "width", "changed"), [(16, 16, 1), (40, 70, 300), (64, 48, 3072)]
)
def test_psnr_is_skimages_bit_for_bit(height: int, width: int, changed: int) -> None:
    from skimage.metrics import peak_signal_noise_ratio

    rng = np.random.default_rng(height)
    first = rng.integers(0, 256, size=(height, width, 3), dtype=np.uint8)
    second = first.copy()
    pixels = rng.choice(height * width, size=changed, replace=False)
    second.reshape(-1, 3)[pixels] = rng.integers(0, 256, size=(changed, 3), dtype=np.uint8)
    whole = (0, height, 0, width)  # the box is the image: no area correction
    expected = peak_signal_noise_ratio(first, second, data_range=255)
    assert peak_signal_noise_ratio_where_changed(first, second, whole) == expected


def test_changed_box_is_tight() -> None:
    first = np.zeros((20, 30, 3), np.uint8)
    second = first.copy()
    assert changed_box(first, second) is None
    second[3, 7, 1] = 5
    second[11, 2, 0] = 9
    assert changed_box(first, second) == (3, 12, 2, 8)


def test_the_diff_picture_is_the_dimmed_grey_of_its_definition_with_marks() -> None:
    """diff_image looks its greys up; they are the float32 arithmetic that defines them."""
    rng = np.random.default_rng(23)
    color = rng.integers(0, 256, size=(40, 50, 3), dtype=np.uint8)
    color[0, :3] = [(0, 0, 0), (255, 255, 255), (255, 255, 254)]  # the ends of the range
    depth = rng.uniform(1.0, 2.0, size=(40, 50)).astype(np.float32)
    depth[:5] = 0.0  # background
    expected = RenderedImage(color=color, depth=depth)
    moved = color.copy()
    moved[10:20, 10:20] = rng.integers(0, 256, size=(10, 10, 3), dtype=np.uint8)
    deeper = depth + np.where(rng.random(depth.shape) < 0.2, 1e-3, 0.0).astype(np.float32)
    actual = RenderedImage(color=moved, depth=deeper)
    tolerance = Tolerance(color_threshold=20)
    classes = classify(actual, expected, tolerance)
    grey = (color.astype(np.float32).mean(axis=-1) * 0.35).astype(np.uint8)
    want = np.repeat(grey[..., None], 3, axis=-1)
    want[classes.depth_only] = (0, 255, 255)
    want[classes.differing] = (255, 0, 255)
    assert classes.depth_only.any()
    assert classes.differing.any()
    np.testing.assert_array_equal(diff_image(actual, expected, tolerance), want)
    np.testing.assert_array_equal(diff_image(actual, expected, tolerance, classes), want)
    comparison = compare(actual, expected, tolerance)
    assert comparison.classes is not None
    np.testing.assert_array_equal(comparison.classes.differing, classes.differing)


@pytest.mark.parametrize("seed", range(4))
def test_classes_and_metrics_are_their_definitions_on_the_whole_image_bit_for_bit(
    seed: int,
) -> None:
    """classify and compute_metrics work in uint8 and on the box where colours differ;
    every value is the same as the definition's on the whole image, in int16 and float."""
    rng = np.random.default_rng(seed)
    base = frame(seed, size=64)
    color, depth = base.color.copy(), base.depth.copy()
    patch = rng.random((64, 64)) < 0.05 * (seed + 1)
    patch[: 8 * seed] = False  # a box that does not reach every edge
    color[patch] = rng.integers(0, 256, size=(int(patch.sum()), 3), dtype=np.uint8)
    depth[rng.random((64, 64)) < 0.1] = 0.0  # coverage changes
    depth[rng.random((64, 64)) < 0.1] += np.float32(3e-4)
    # flipped views, as renders are (rows bottom first in memory)
    flipped = RenderedImage(color=np.flip(np.flip(color, 0).copy(), 0), depth=depth)
    base = RenderedImage(color=np.flip(np.flip(base.color, 0).copy(), 0), depth=base.depth)
    assert flipped.color.strides[0] < 0
    actual, expected = flipped, base
    tolerance = Tolerance(color_threshold=8)

    signed = actual.color.astype(np.int16) - expected.color.astype(np.int16)
    largest = np.abs(signed).max(axis=-1)
    covered_a, covered_b = actual.depth > 0, expected.depth > 0
    differing = (largest > 8) | (covered_a != covered_b)
    classes = classify(actual, expected, tolerance)
    assert classes.color_error.dtype == np.int16
    assert np.array_equal(classes.color_error, largest)
    assert np.array_equal(classes.differing, differing)

    metrics = compare(actual, expected, tolerance).metrics
    assert metrics.differing_pixels == int(differing.sum())
    assert metrics.differing_fraction == float(differing.mean())
    assert metrics.coverage_mismatch == int((covered_a != covered_b).sum())
    assert metrics.max_color_error == int(largest.max())
    assert metrics.rms == math.sqrt(float(np.square(signed.astype(np.int64)).sum()) / signed.size)


def test_a_count_of_pixels_is_said_as_a_sentence_says_it() -> None:
    from harness.judge.compare import pixels_differ

    assert pixels_differ(1) == "1 pixel differs"
    assert pixels_differ(0) == "0 pixels differ"
    assert pixels_differ(62, "edge") == "62 edge pixels differ"

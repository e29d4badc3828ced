"""Compare two rendered frames: every metric, and one verdict.

A frame passes when at most ``max_differing_pixels`` pixels *differ* (some colour channel
off by more than ``color_threshold`` levels, or geometry covering the pixel in one image
and not in the other) and, where both images have geometry, depth never differs by more
than ``max_depth_error`` scene units.  SSIM, PSNR and RMS are reported as evidence for
people; they do not decide (why: the README, "How a frame is judged").
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harness.render.image import RenderedImage
from harness.scene.tolerance import Tolerance

__all__ = [
    "Comparison",
    "Metrics",
    "PixelClasses",
    "Tolerance",
    "classify",
    "compare",
    "compute_metrics",
    "diff_image",
    "rejections",
]


@dataclass(frozen=True, kw_only=True)
class Metrics:
    """Everything measured between two frames of the same size."""

    differing_pixels: int
    differing_fraction: float
    coverage_mismatch: int
    max_color_error: int
    rms: float
    psnr: float
    ssim: float
    max_depth_error: float

    def to_dict(self) -> dict[str, Any]:
        values = asdict(self)
        values["psnr"] = None if math.isinf(self.psnr) else self.psnr  # JSON has no inf
        return values

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> Metrics:
        """The metrics :meth:`to_dict` gave (as ``results.json`` holds them)."""
        known = {item.name: values[item.name] for item in fields(cls)}
        return cls(**{**known, "psnr": math.inf if known["psnr"] is None else known["psnr"]})

    def summary(self) -> str:
        psnr = "inf" if math.isinf(self.psnr) else f"{self.psnr:.1f}"
        return (
            f"differing={self.differing_pixels}px ({self.differing_fraction:.3%}) "
            f"max_color={self.max_color_error} depth={self.max_depth_error:.2e} "
            f"rms={self.rms:.3f} psnr={psnr} ssim={self.ssim:.5f}"
        )


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """The verdict, the metrics it was based on, and the tolerance that judged them."""

    passed: bool
    metrics: Metrics
    tolerance: Tolerance
    reasons: tuple[str, ...]
    #: The pixels' classification the verdict was read from, for :func:`diff_image`
    #: (``None`` from a rule that classifies otherwise).
    classes: PixelClasses | None = field(default=None, repr=False, compare=False)


def compare(actual: RenderedImage, expected: RenderedImage, tolerance: Tolerance) -> Comparison:
    """Measure ``actual`` against ``expected`` and judge it with ``tolerance``."""
    classes = classify(actual, expected, tolerance)
    metrics = compute_metrics(actual, expected, tolerance, classes)
    reasons = _reasons(metrics.differing_pixels, metrics.max_depth_error, tolerance)
    return Comparison(
        passed=not reasons, metrics=metrics, tolerance=tolerance, reasons=reasons, classes=classes
    )


def rejections(
    actual: RenderedImage, expected: RenderedImage, tolerance: Tolerance
) -> tuple[str, ...]:
    """Why ``tolerance`` rejects ``actual`` (empty: it passes); :func:`compare`'s verdict
    without the metrics that do not decide (SSIM, PSNR, RMS)."""
    classes = classify(actual, expected, tolerance)
    depth = float(classes.depth_error[classes.both_covered].max(initial=0.0))
    return _reasons(int(classes.differing.sum()), depth, tolerance)


def pixels_differ(count: int, kind: str = "") -> str:
    """``1 pixel differs``, ``2 edge pixels differ``: a count of pixels, as a sentence says it."""
    kind = f"{kind} " if kind else ""
    return f"1 {kind}pixel differs" if count == 1 else f"{count} {kind}pixels differ"


def _reasons(differing: int, depth_error: float, tolerance: Tolerance) -> tuple[str, ...]:
    reasons = []
    if differing > tolerance.max_differing_pixels:
        reasons.append(f"{pixels_differ(differing)} (> {tolerance.max_differing_pixels})")
    if depth_error > tolerance.max_depth_error:
        reasons.append(f"depth differs by {depth_error:.2e} (> {tolerance.max_depth_error:g})")
    return tuple(reasons)


@dataclass(frozen=True, eq=False)
class PixelClasses:
    """Every pixel of a pair of frames, classified once, by the rule in this module's docstring.

    All masks are ``(H, W) bool``; ``color_error`` is the largest channel
    difference per pixel, ``(H, W) int16``, and ``depth_error`` the absolute
    depth difference, ``(H, W) float32`` (meaningful where ``both_covered``).
    The verdict (:func:`compute_metrics`), the diff picture
    (:func:`diff_image`) and the report's cluster boxes all read these.
    """

    color_error: NDArray[np.int16]
    depth_error: NDArray[np.float32]
    coverage_mismatch: NDArray[np.bool_]
    both_covered: NDArray[np.bool_]
    differing: NDArray[np.bool_]
    depth_only: NDArray[np.bool_]


def classify(actual: RenderedImage, expected: RenderedImage, tolerance: Tolerance) -> PixelClasses:
    """Classify every pixel: colour or coverage differs, depth alone differs, or neither."""
    if actual.depth.shape != expected.depth.shape:
        raise ValueError(f"image sizes differ: {actual.size} against {expected.size}")
    color_error = _largest_channel(_absolute_difference(actual.color, expected.color))
    covered_a, covered_b = actual.depth > 0, expected.depth > 0
    coverage = covered_a != covered_b
    both = covered_a & covered_b
    depth_error = np.abs(actual.depth - expected.depth)
    differing = (color_error > tolerance.color_threshold) | coverage
    depth_only = both & (depth_error > tolerance.max_depth_error) & ~differing
    return PixelClasses(
        color_error=color_error,
        depth_error=depth_error,
        coverage_mismatch=coverage,
        both_covered=both,
        differing=differing,
        depth_only=depth_only,
    )


def compute_metrics(
    actual: RenderedImage,
    expected: RenderedImage,
    tolerance: Tolerance,
    classes: PixelClasses | None = None,
) -> Metrics:
    """All metrics of ``actual`` against ``expected``; SSIM and PSNR are scikit-image's.
    ``classes``: the pair's :func:`classify`, if already computed."""
    if classes is None:
        classes = classify(actual, expected, tolerance)
    box = _bounding_box(classes.color_error > 0)  # changed_box(expected.color, actual.color)
    psnr = peak_signal_noise_ratio_where_changed(expected.color, actual.color, box)
    ssim = structural_similarity_where_changed(expected.color, actual.color, box)
    differing = int(np.count_nonzero(classes.differing))
    return Metrics(
        differing_pixels=differing,
        differing_fraction=differing / classes.differing.size,
        coverage_mismatch=int(np.count_nonzero(classes.coverage_mismatch)),
        max_color_error=int(classes.color_error.max()),
        rms=math.sqrt(
            _sum_of_squared_differences(actual.color, expected.color, box) / actual.color.size
        ),
        psnr=psnr,
        ssim=ssim,
        max_depth_error=float(classes.depth_error[classes.both_covered].max(initial=0.0)),
    )


def _absolute_difference(first: NDArray[np.uint8], second: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """``|first − second|`` channel by channel, exactly, in ``uint8`` (it is at most 255):
    a third of the memory traffic of the same in ``int16``."""
    return np.maximum(first, second) - np.minimum(first, second)


def _largest_channel(values: NDArray[np.uint8]) -> NDArray[np.int16]:
    """Per-pixel maximum over the three channels, as ``int16`` (``max(axis=-1)`` is
    several times slower)."""
    largest = np.maximum(values[..., 0], values[..., 1])
    np.maximum(largest, values[..., 2], out=largest)
    return largest.astype(np.int16)


def _sum_of_squared_differences(
    first: NDArray[np.uint8], second: NDArray[np.uint8], box: Box | None
) -> int:
    """Σ (first − second)² over every channel of every pixel, summed over ``box``, the
    smallest box holding every pixel where the two differ (outside it each term is 0;
    the sum is of integers, so exact in any order)."""
    if box is None:
        return 0
    top, bottom, left, right = box
    difference = _absolute_difference(first[top:bottom, left:right], second[top:bottom, left:right])
    return int(np.square(difference, dtype=np.int32).sum(dtype=np.int64))


#: scikit-image's default SSIM window is 7×7 uniform: a radius of 3 pixels.
SSIM_RADIUS = 3

Box = tuple[int, int, int, int]  # top, bottom, left, right (exclusive)


def changed_box(first: NDArray[np.uint8], second: NDArray[np.uint8]) -> Box | None:
    """The smallest box holding every pixel where the two RGB images differ; ``None`` if none."""
    return _bounding_box(np.any(first != second, axis=-1))


def _bounding_box(mask: NDArray[np.bool_]) -> Box | None:
    """The smallest box holding every true pixel of ``(H, W)`` ``mask``; ``None`` if none."""
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return None
    columns = np.flatnonzero(mask[rows[0] : rows[-1] + 1].any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(columns[0]), int(columns[-1]) + 1


def peak_signal_noise_ratio_where_changed(
    first: NDArray[np.uint8], second: NDArray[np.uint8], box: Box | None
) -> float:
    """scikit-image's PSNR of the whole images, computed on the box where they differ.

    Outside the box the squared error is zero, so the whole image's mean
    squared error is the box's scaled by the ratio of their areas: PSNR
    gains 10·log10(image area / box area).  Infinite for identical images.
    """
    if box is None:
        return math.inf
    top, bottom, left, right = box
    inside = _peak_signal_noise_ratio(
        first[top:bottom, left:right], second[top:bottom, left:right], data_range=255.0
    )
    area = first.shape[0] * first.shape[1]
    return float(inside + 10.0 * math.log10(area / ((bottom - top) * (right - left))))


def _peak_signal_noise_ratio(
    first: NDArray[np.uint8], second: NDArray[np.uint8], *, data_range: float
) -> np.float64:
    """``skimage.metrics.peak_signal_noise_ratio`` for two ``uint8`` images, step for step.

    Restated rather than imported: skimage's module imports ``scipy.stats``
    (a quarter of a second) for a function this one does not use.  The tests
    hold the two to bit-for-bit equality.
    """
    difference = first.astype(np.float64) - second.astype(np.float64)
    mean_squared_error = np.mean(difference**2, dtype=np.float64)
    return np.float64(10 * np.log10((data_range**2) / mean_squared_error))


def import_metrics() -> None:
    """Import what :func:`structural_similarity_where_changed` needs (scikit-image's
    metrics and, through them, scipy: 0.15–0.2 s), ahead of the first measured frame."""
    from skimage.metrics import structural_similarity  # noqa: F401  (skimage loads lazily)


def structural_similarity_where_changed(
    first: NDArray[np.uint8], second: NDArray[np.uint8], box: Box | None
) -> float:
    """scikit-image's mean SSIM of two RGB images, computed only where it can differ from 1.

    Where a 7×7 window holds the same pixels in both images, the two means,
    variances and the covariance coincide, so the SSIM map there is 1.  The
    mean over the whole image (skimage's: every window centre at least 3
    pixels from the border, averaged per channel) is therefore the sum of
    the map over centres whose window touches a changed pixel, plus 1 for
    every other centre.  That map is computed by skimage on the smallest
    crop that holds those windows.  Agrees with skimage on the full image to
    rounding (about 1e-16); a frame that changes in a few edge pixels costs
    a fraction of the full computation.
    """
    from skimage.metrics import structural_similarity

    if box is None:
        return 1.0
    height, width = first.shape[:2]
    r = SSIM_RADIUS
    top, bottom, left, right = box
    # data needed by those windows: 2r around the changes, within the image
    y0, y1 = max(top - 2 * r, 0), min(bottom + 2 * r, height)
    x0, x1 = max(left - 2 * r, 0), min(right + 2 * r, width)
    _, ssim_map = structural_similarity(
        first[y0:y1, x0:x1], second[y0:y1, x0:x1], channel_axis=-1, data_range=255, full=True
    )
    # window centres that touch a change, within skimage's valid area
    cy0, cy1 = max(top - r, r), min(bottom + r, height - r)
    cx0, cx1 = max(left - r, r), min(right + r, width - r)
    region = ssim_map[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0]
    centres = (height - 2 * r) * (width - 2 * r)
    untouched = centres - region.shape[0] * region.shape[1]
    per_channel = (region.sum(axis=(0, 1), dtype=np.float64) + untouched) / centres
    return float(per_channel.mean())


def diff_image(
    actual: RenderedImage,
    expected: RenderedImage,
    tolerance: Tolerance,
    classes: PixelClasses | None = None,
) -> NDArray[np.uint8]:
    """A picture of where two frames differ, ``(H, W, 3) uint8``, from :func:`classify`
    (``classes``, if the pair has been classified already).

    The expected frame is shown dimmed and grey (the mean of its channels
    times 0.35, truncated); pixels that differ in colour or coverage are
    magenta, and pixels whose depth alone is out of tolerance are cyan.
    """
    if classes is None:
        classes = classify(actual, expected, tolerance)
    color = expected.color
    shade = color[..., 0].astype(np.uint16)  # the channel sum picks the grey (_palette)
    shade += color[..., 1]
    shade += color[..., 2]
    np.putmask(shade, classes.depth_only, _DEPTH_ONLY)
    np.putmask(shade, classes.differing, _DIFFERING)
    return np.take(_palette(), shade, axis=0)


_DEPTH_ONLY, _DIFFERING = 3 * 255 + 1, 3 * 255 + 2  # the palette's entries after the greys


@functools.cache
def _palette() -> NDArray[np.uint8]:
    """The colours of :func:`diff_image`, ``(768, 3) uint8``: the dimmed grey of every
    channel sum 0–765, then cyan and magenta.

    The grey is defined by float32 arithmetic on each pixel
    (``color.astype(np.float32).mean(axis=-1) * 0.35``, truncated).  A
    pixel's mean depends on its channel sum alone (a float32 sum of three
    integers below 2²⁴ is exact in any order), so the same arithmetic on one
    pixel of each sum gives every grey, and a lookup replaces it.
    """
    sums = np.arange(3 * 255 + 1)
    channels = np.stack([sums.clip(0, 255), (sums - 255).clip(0, 255), (sums - 510).clip(0, 255)])
    pixels = channels.T.astype(np.uint8)
    grey = np.asarray(pixels.astype(np.float32).mean(axis=-1) * 0.35).astype(np.uint8)
    marks = np.array([(0, 255, 255), (255, 0, 255)], dtype=np.uint8)
    return np.concatenate([np.repeat(grey[:, None], 3, axis=1), marks])

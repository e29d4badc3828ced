"""What a report computes from a failing frame's evidence files: clusters and depth colours.

Nothing here decides a verdict; it only explains one.  A pixel *differs* by the rule of
:mod:`harness.judge.compare`: some colour channel is off by more than ``color_threshold``
levels, or geometry covers it in one image and not in the other (coverage needs both
depth images; without them only colour is used).  Boxes are ``(top, left, bottom,
right)`` in pixels, bottom and right exclusive, largest cluster first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: How strongly a depth difference just past the tolerance is tinted (0 white, 1 full colour).
MIN_TINT = 0.25


@dataclass(frozen=True, kw_only=True)
class Cluster:
    """One connected group of differing pixels (8-connected) and its bounding box."""

    top: int
    left: int
    bottom: int
    right: int
    pixels: int

    @property
    def width(self) -> int:
        return self.right - self.left

    @property
    def height(self) -> int:
        return self.bottom - self.top


def differing_mask(
    expected: NDArray[np.uint8],
    actual: NDArray[np.uint8],
    color_threshold: int,
    depths: tuple[NDArray[np.float32], NDArray[np.float32]] | None = None,
) -> NDArray[np.bool_]:
    """``(H, W)`` True where the pixel differs; ``depths`` is (expected, actual) or None."""
    if expected.shape != actual.shape:
        raise ValueError(f"image sizes differ: {expected.shape} against {actual.shape}")
    # |a − b| in uint8 without overflow, then the largest channel (``max(axis=-1)`` is slower)
    error = np.maximum(actual, expected) - np.minimum(actual, expected)
    mask: NDArray[np.bool_] = (
        np.maximum(np.maximum(error[..., 0], error[..., 1]), error[..., 2]) > color_threshold
    )
    if depths is not None and depths[0].shape == expected.shape[:2] == depths[1].shape:
        mask |= (depths[0] > 0) != (depths[1] > 0)
    return mask


def clusters(mask: NDArray[np.bool_]) -> list[Cluster]:
    """Connected clusters of ``mask`` from skimage's ``label``/``regionprops``, largest first."""
    from skimage.measure import label, regionprops

    if not mask.any():
        return []
    found = [
        Cluster(
            top=int(r.bbox[0]),
            left=int(r.bbox[1]),
            bottom=int(r.bbox[2]),
            right=int(r.bbox[3]),
            pixels=int(r.area),
        )
        for r in regionprops(label(mask, connectivity=2))  # type: ignore[no-untyped-call]
    ]
    return sorted(found, key=lambda c: (-c.pixels, c.top, c.left))


def depth_difference_colours(
    expected: NDArray[np.float32], actual: NDArray[np.float32], tolerance: float
) -> tuple[NDArray[np.uint8], float]:
    """A false-colour picture of ``actual − expected`` depth, and its largest absolute value.

    Where both images have geometry: white within ``tolerance``; beyond it,
    red where the actual surface is farther and blue where it is nearer, on
    a log scale from a pale tint just past the tolerance to full colour at
    the largest difference.  A log scale, because one occluding edge can be
    off by a whole unit while a face tilted by 0.1° is off by 1e-3: both
    must show.  Covered in only one image: magenta.  Empty in both: black.
    """
    if expected.shape != actual.shape:
        raise ValueError(f"depth sizes differ: {expected.shape} against {actual.shape}")
    covered_e, covered_a = expected > 0, actual > 0
    covered = covered_e | covered_a
    picture = np.zeros((*expected.shape, 3), dtype=np.uint8)
    rows, columns = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    if rows.size == 0:
        return picture, 0.0
    # only the box that holds geometry: the rest is black
    box = np.s_[rows[0] : rows[-1] + 1, columns[0] : columns[-1] + 1]
    covered_e, covered_a = covered_e[box], covered_a[box]
    both = covered_e & covered_a
    delta = np.where(both, actual[box] - expected[box], np.float32(0))
    size = np.abs(delta)
    largest = float(size.max(initial=0.0))
    floor = max(tolerance, 1e-12)
    strength = np.zeros(delta.shape, dtype=np.float32)
    if largest > floor:
        ratio = np.log(np.maximum(size, floor) / floor) / np.float32(math.log(largest / floor))
        strength = np.where(size > floor, MIN_TINT + (1 - MIN_TINT) * ratio, 0)
    fade = (255 * (1 - strength)).astype(np.uint8)
    farther = delta >= 0
    inside = picture[box]
    inside[..., 0] = np.where(farther, 255, fade)
    inside[..., 1] = fade
    inside[..., 2] = np.where(farther, fade, 255)
    inside[~both] = 0
    inside[covered_e != covered_a] = (255, 0, 255)
    return picture, largest

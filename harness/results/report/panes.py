"""What a card shows of a result's images: links to the evidence and the pictures computed from it.

Only results that did not pass get here.  The differing pixels' clusters
and the depth difference come from :mod:`harness.results.report.pixels`; a view
whose files are absent (no depth EXRs, no golden) is left out, not faked.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from harness.results.report.files import png_size, read_depth, read_rgb
from harness.results.report.pixels import (
    Cluster,
    clusters,
    depth_difference_colours,
    differing_mask,
)

#: The largest cluster's crop is drawn at most this many pixels on its longer side.
CROP_SIDE = 160
CROP_MARGIN = 2
#: A crop shows at least this many pixels each way (less only where the image is smaller),
#: so that the pixels around a thin cluster show too.
CROP_MIN = 48
#: Panes open at the zoom that draws the image about this many pixels wide.
FIT_SIDE = 256

Link = Callable[[Path], str]
"""Turns an evidence file into the URL the page uses (relative path or ``data:`` URI)."""
Picture = Callable[[str, Any], str]
"""Saves a computed ``(H, W, 3) uint8`` picture under a name and returns its URL."""


@dataclass(frozen=True, kw_only=True)
class Crop:
    """The largest cluster, drawn ``scale`` times larger: a window onto each image."""

    top: int
    left: int
    height: int
    width: int
    scale: int


@dataclass(frozen=True, kw_only=True)
class Images:
    """URLs of what a card shows; ``first``/``second`` label the expected and actual panes."""

    expected: str = ""
    actual: str = ""
    diff: str = ""
    depth: str = ""
    depth_scale: str = ""
    first: str = "expected"
    second: str = "actual"
    width: int = 0
    height: int = 0
    zoom: int = 1  # the zoom the panes open at
    boxes: tuple[Cluster, ...] = ()
    crop: Crop | None = None

    @property
    def focus(self) -> tuple[float, float]:
        """``(x, y)``, in image pixels, where zoom centres: the largest cluster's middle, or
        the image's."""
        if self.boxes:
            largest = self.boxes[0]
            return (largest.left + largest.right) / 2, (largest.top + largest.bottom) / 2
        return self.width / 2, self.height / 2

    @property
    def both(self) -> bool:
        return bool(self.expected and self.actual and self.width)


def images_for(
    link: Link,
    picture: Picture,
    label: str,
    paths: tuple[Path | None, ...],
    depths: tuple[Path | None, Path | None],
    tolerance: dict[str, Any],
    *,
    explain: bool,
) -> Images:
    """Links to ``paths`` (expected, actual, diff), sized from the PNG header; with
    ``explain`` (a failure) and both images readable, also the clusters of differing
    pixels, the largest one's crop and, with both ``depths``, the depth difference,
    saved through ``picture`` as ``<label>.depth-difference.png``."""
    expected_path, actual_path, diff_path = paths
    links = Images(
        expected=link(expected_path) if expected_path else "",
        actual=link(actual_path) if actual_path else "",
        diff=link(diff_path) if diff_path else "",
    )
    if explain and expected_path is not None and actual_path is not None:
        expected, actual = read_rgb(expected_path), read_rgb(actual_path)
    else:
        expected = actual = None
    if expected is not None and actual is not None and expected.shape == actual.shape:
        size: tuple[int, int] | None = (actual.shape[1], actual.shape[0])
    else:
        expected = actual = None
        size = next((s for p in (actual_path, expected_path) if p and (s := png_size(p))), None)
    if size is None:
        return links
    width, height = size
    zoom = max(1, min(16, FIT_SIDE // max(width, height)))
    links = replace(links, width=width, height=height, zoom=zoom)
    if expected is None or actual is None:
        return links
    depth_e = read_depth(depths[0]) if depths[0] else None
    depth_a = read_depth(depths[1]) if depths[1] else None
    pair = None
    depth_url = depth_scale = ""
    if depth_e is not None and depth_a is not None and depth_e.shape == depth_a.shape:
        pair = (depth_e, depth_a)
        allowed = float(tolerance.get("max_depth_error", 0.0))
        colours, scale = depth_difference_colours(depth_e, depth_a, allowed)
        depth_url = picture(f"{label}.depth-difference.png", colours)
        depth_scale = f"{allowed:g} … {scale:.3g}"
    found = clusters(
        differing_mask(expected, actual, int(tolerance.get("color_threshold", 0)), pair)
    )
    return replace(
        links,
        depth=depth_url,
        depth_scale=depth_scale,
        boxes=tuple(found),
        crop=_crop(found[0], width, height) if found else None,
    )


def _crop(cluster: Cluster, width: int, height: int) -> Crop:
    """The cluster and a margin, widened to :data:`CROP_MIN` about its middle, inside the image."""
    top, bottom = _span(cluster.top, cluster.bottom, height)
    left, right = _span(cluster.left, cluster.right, width)
    side = max(bottom - top, right - left)
    return Crop(
        top=top,
        left=left,
        height=bottom - top,
        width=right - left,
        scale=max(1, min(16, CROP_SIDE // side)),
    )


def _span(start: int, end: int, size: int) -> tuple[int, int]:
    """``[start, end)`` with :data:`CROP_MARGIN` each side, at least :data:`CROP_MIN` long
    (or ``size``), moved inside ``[0, size)``."""
    start, end = max(start - CROP_MARGIN, 0), min(end + CROP_MARGIN, size)
    length = min(CROP_MIN, size)
    if end - start < length:
        start = min(max((start + end - length) // 2, 0), size - length)
        end = start + length
    return start, end

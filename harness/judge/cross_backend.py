"""Judging a frame rendered by one rasteriser against goldens made by another.

OSMesa (the goldens) samples each pixel once, at its centre; EGL renders with 4× MSAA.
:func:`compare_across` takes a render, its golden and the tolerance, and gives a
:class:`~harness.judge.compare.Comparison` with the strict metrics and the verdict of a
declared :class:`CrossRasterizerRule`: colour and coverage may differ only in a band along
the golden's edges (:func:`edge_band`), depth away from it only by one sub-pixel sample
offset per frame (:func:`fit_offset`).  Why: ``docs/internals.md``, "The cross-rasterizer rule".
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harness.judge.compare import Comparison, classify, compute_metrics, pixels_differ
from harness.render.image import RenderedImage
from harness.scene.tolerance import Tolerance

__all__ = ["DEFAULT_RULE", "CrossRasterizerRule", "compare_across", "edge_band", "fit_offset"]

#: The largest sample offset of the standard 4× MSAA pattern, (±6/16, ±2/16) of a pixel.
LARGEST_SAMPLE_OFFSET_PX = math.sqrt(40) / 16


@dataclass(frozen=True, kw_only=True)
class CrossRasterizerRule:
    """How a frame from one rasteriser may differ from a golden made by another."""

    name: str = "cross-rasterizer"
    band_px: int = 1
    kink_ratio: float = 0.5  # a depth kink: one-sided slopes differ by this part of the larger
    kink_floor: float = 1e-4  # ... plus this, scene units per pixel
    max_band_fraction: float = 0.01
    sample_offset_px: float = LARGEST_SAMPLE_OFFSET_PX
    gradient_error: float = 0.02  # κ
    depth_epsilon: float = 2e-5  # ε, scene units

    def __post_init__(self) -> None:
        if self.band_px < 0 or not 0 <= self.max_band_fraction <= 1:
            raise ValueError(f"{self.name}: band_px >= 0 and 0 <= max_band_fraction <= 1")
        if min(self.sample_offset_px, self.gradient_error, self.depth_epsilon) < 0:
            raise ValueError(f"{self.name}: offsets and errors must be >= 0")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def summary(self) -> str:
        r = self.sample_offset_px
        return (
            f"{self.name} rule: colour and coverage may differ only within {self.band_px}px of "
            f"the golden's edges, in at most {self.max_band_fraction:.0%} of the frame; away "
            f"from edges depth may differ by one sub-pixel sample offset s (|s| <= {r:.3f}px) "
            f"along the depth gradient, "
            f"+ {self.gradient_error:g}·{r:.3f}px·|grad z| + {self.depth_epsilon:g}"
        )


DEFAULT_RULE = CrossRasterizerRule()


def edge_band(
    golden: RenderedImage, color_threshold: int, rule: CrossRasterizerRule = DEFAULT_RULE
) -> NDArray[np.bool_]:
    """``(H, W) bool``: pixels within ``rule.band_px`` of an edge of ``golden``: where
    coverage changes, a colour channel changes by more than ``color_threshold``, or depth
    kinks or jumps (``rule.kink_ratio``, ``rule.kink_floor``)."""
    color = golden.color.astype(np.int16)
    depth = golden.depth.astype(np.float64)
    covered = depth > 0
    edge = np.zeros(covered.shape, bool)
    for axis in (0, 1):
        step = np.abs(np.diff(color, axis=axis)).max(axis=-1) > color_threshold
        step |= np.diff(covered, axis=axis)
        _mark_pairs(edge, step, axis)
        forward = np.diff(depth, axis=axis)  # z(p+1) − z(p), one shorter along axis
        before, after = _trim(forward, axis, 0, 1), _trim(forward, axis, 1, 0)
        larger = np.maximum(np.abs(after), np.abs(before))
        kink = np.abs(after - before) > rule.kink_ratio * larger + rule.kink_floor
        both = _trim(covered, axis, 0, 2) & _trim(covered, axis, 1, 1) & _trim(covered, axis, 2, 0)
        centre = np.zeros(covered.shape, bool)
        _trim(centre, axis, 1, 1)[...] = kink & both
        edge |= centre | _shift(centre, axis, 1) | _shift(centre, axis, -1)
    return _grow(edge, rule.band_px)


def compare_across(
    actual: RenderedImage,
    expected: RenderedImage,
    tolerance: Tolerance,
    rule: CrossRasterizerRule = DEFAULT_RULE,
) -> Comparison:
    """Judge ``actual`` against a golden from another rasteriser by ``rule``.

    The metrics are the strict ones (evidence for people); the verdict is the rule's.
    """
    metrics = compute_metrics(actual, expected, tolerance)
    classes = classify(actual, expected, tolerance)
    band = edge_band(expected, tolerance.color_threshold, rule)
    reasons = []
    outside = int((classes.differing & ~band).sum())
    if outside:
        reasons.append(f"{pixels_differ(outside)} away from the golden's edges ({rule.name})")
    inside = int((classes.differing & band).sum())
    cap = int(rule.max_band_fraction * band.size)
    if inside > cap:
        reasons.append(f"{pixels_differ(inside, 'edge')} (> {cap}, {rule.name})")
    excess = depth_excess(actual, expected, band, rule)
    if excess > 0:
        reasons.append(
            f"depth differs by {excess:.2e} beyond one sub-pixel sample offset ({rule.name})"
        )
    return Comparison(
        passed=not reasons, metrics=metrics, tolerance=tolerance, reasons=tuple(reasons)
    )


def depth_excess(
    actual: RenderedImage,
    expected: RenderedImage,
    band: NDArray[np.bool_],
    rule: CrossRasterizerRule,
) -> float:
    """How far the worst interior pixel exceeds the depth bound; ``<= 0`` within it."""
    golden = expected.depth.astype(np.float64)
    interior = (golden > 0) & (actual.depth > 0) & ~band
    if not interior.any():
        return 0.0
    rows, columns = (np.asarray(g, np.float64) for g in np.gradient(golden))
    gradient = np.stack([columns[interior], rows[interior]], axis=-1)  # (x, y) per pixel
    difference = actual.depth[interior].astype(np.float64) - golden[interior]
    offset = fit_offset(gradient, difference, rule.sample_offset_px)
    residual = np.abs(difference - gradient @ offset)
    slope = np.hypot(gradient[:, 0], gradient[:, 1])
    bound = rule.depth_epsilon + rule.gradient_error * rule.sample_offset_px * slope
    return float((residual - bound).max())


def fit_offset(
    gradient: NDArray[np.float64], difference: NDArray[np.float64], radius: float
) -> NDArray[np.float64]:
    """The offset ``s``, ``|s| <= radius``, that best explains ``difference ≈ gradient @ s``.

    Least squares on a ball: if the plain solution lies outside, the best ``s``
    on the circle is ``(GᵀG + λI)⁻¹Gᵀd`` for the ``λ > 0`` that gives
    ``|s| = radius`` (found by bisection; ``|s|`` falls as ``λ`` grows).  Just
    scaling the plain solution down would be wrong when the gradients are
    nearly parallel (one face in view): then many offsets fit, and the plain
    one is the longest.
    """
    normal = gradient.T @ gradient
    right = gradient.T @ difference

    def solve(damping: float) -> NDArray[np.float64]:
        solution = np.linalg.lstsq(normal + damping * np.eye(2), right, rcond=None)[0]
        return np.asarray(solution, dtype=np.float64)

    offset = solve(0.0)
    if np.hypot(*offset) <= radius:
        return offset
    low, high = 0.0, float(np.trace(normal)) + 1.0
    while np.hypot(*solve(high)) > radius:
        high *= 2
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (middle, high) if np.hypot(*solve(middle)) > radius else (low, middle)
    return solve(high)


def _trim(array: NDArray[Any], axis: int, start: int, end: int) -> NDArray[Any]:
    """``array`` without ``start`` leading and ``end`` trailing entries along ``axis`` (a view)."""
    index: list[slice] = [slice(None)] * array.ndim
    index[axis] = slice(start, array.shape[axis] - end)
    return array[tuple(index)]


def _mark_pairs(edge: NDArray[np.bool_], step: NDArray[np.bool_], axis: int) -> None:
    """Mark both pixels of every neighbouring pair along ``axis`` where ``step`` is set."""
    _trim(edge, axis, 0, 1)[...] |= step
    _trim(edge, axis, 1, 0)[...] |= step


def _shift(mask: NDArray[np.bool_], axis: int, by: int) -> NDArray[np.bool_]:
    """``mask`` moved ``by`` pixels along ``axis``, filled with False."""
    moved = np.zeros_like(mask)
    if by > 0:
        _trim(moved, axis, by, 0)[...] = _trim(mask, axis, 0, by)
    else:
        _trim(moved, axis, 0, -by)[...] = _trim(mask, axis, -by, 0)
    return moved


def _grow(mask: NDArray[np.bool_], pixels: int) -> NDArray[np.bool_]:
    """``mask`` dilated by ``pixels`` with a 3×3 square, one pixel at a time."""
    for _ in range(pixels):
        rows = mask | _shift(mask, 0, 1) | _shift(mask, 0, -1)
        mask = rows | _shift(rows, 1, 1) | _shift(rows, 1, -1)
    return mask

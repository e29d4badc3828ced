"""A result's metrics beside the tolerances that judge them, formatted for the report."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, kw_only=True)
class MetricRow:
    name: str
    value: str
    limit: str = ""  # the tolerance it is judged by, "" when it only informs
    failed: bool = False


def metric_rows(record: dict[str, Any]) -> tuple[MetricRow, ...]:
    """Metrics beside the tolerance that judges them; ``failed`` marks the criterion broken."""
    metrics, tolerance = record.get("metrics"), record.get("tolerance") or {}
    if not metrics:
        return ()
    rows: list[MetricRow] = []
    pixels, allowed = metrics.get("differing_pixels"), tolerance.get("max_differing_pixels")
    judged = record.get("status") in {"fail", "pass"} and record.get("expect") != "differ"
    if pixels is not None:
        rows.append(
            MetricRow(
                name="differing pixels",
                value=f"{pixels} ({metrics.get('differing_fraction', 0):.3%})",
                limit="" if allowed is None else f"≤ {allowed}",
                failed=judged and allowed is not None and pixels > allowed,
            )
        )
    depth, depth_allowed = metrics.get("max_depth_error"), tolerance.get("max_depth_error")
    if depth is not None:
        rows.append(
            MetricRow(
                name="max depth error",
                value=f"{depth:.3g}",
                limit="" if depth_allowed is None else f"≤ {depth_allowed:g}",
                failed=judged and depth_allowed is not None and depth > depth_allowed,
            )
        )
    threshold = tolerance.get("color_threshold")
    informative = [
        ("coverage mismatch", metrics.get("coverage_mismatch"), "{}"),
        ("max colour error", metrics.get("max_color_error"), "{}"),
        ("rms", metrics.get("rms"), "{:.3f}"),
        ("psnr", metrics.get("psnr"), "{:.1f}"),
        ("ssim", metrics.get("ssim"), "{:.5f}"),
    ]
    for name, value, style in informative:
        if name == "psnr" and value is None:
            rows.append(MetricRow(name=name, value="∞"))
        elif value is not None and not (isinstance(value, float) and math.isnan(value)):
            limit = f"a pixel differs above {threshold}" if name == "max colour error" else ""
            rows.append(MetricRow(name=name, value=style.format(value), limit=limit))
    return tuple(rows)

"""Metrics beside their tolerances: which criterion broke is marked, and only that one."""

from __future__ import annotations

from typing import Any

from harness.results.report.metric_rows import metric_rows

TOLERANCE = {"color_threshold": 8, "max_differing_pixels": 0, "max_depth_error": 1e-4}
METRICS = {
    "differing_pixels": 12,
    "differing_fraction": 0.003,
    "coverage_mismatch": 2,
    "max_color_error": 90,
    "rms": 1.5,
    "psnr": None,  # identical images: JSON has no infinity
    "ssim": 0.99,
    "max_depth_error": 5e-5,
}


def rows(**record: Any) -> dict[str, Any]:
    return {row.name: row for row in metric_rows({"tolerance": TOLERANCE, **record})}


def test_the_broken_criterion_is_marked_beside_its_tolerance() -> None:
    found = rows(status="fail", metrics=METRICS)
    assert list(found) == [
        "differing pixels",
        "max depth error",
        "coverage mismatch",
        "max colour error",
        "rms",
        "psnr",
        "ssim",
    ]
    assert found["differing pixels"].value == "12 (0.300%)"
    assert found["differing pixels"].limit == "≤ 0"
    assert found["differing pixels"].failed
    assert found["max depth error"].limit == "≤ 0.0001"
    assert not found["max depth error"].failed
    assert found["max colour error"].limit == "a pixel differs above 8"
    assert found["psnr"].value == "∞"
    assert [name for name, row in found.items() if row.failed] == ["differing pixels"]


def test_depth_alone_can_be_the_broken_criterion() -> None:
    found = rows(status="fail", metrics={**METRICS, "differing_pixels": 0, "max_depth_error": 0.2})
    assert [name for name, row in found.items() if row.failed] == ["max depth error"]


def test_a_differ_check_or_a_measurement_marks_nothing() -> None:
    # a differ check fails because its metrics are *within* tolerance; a measure is not judged
    assert not any(r.failed for r in rows(status="fail", expect="differ", metrics=METRICS).values())
    assert not any(r.failed for r in rows(status="measured", metrics=METRICS).values())


def test_no_metrics_no_rows() -> None:
    assert metric_rows({"status": "error", "metrics": None}) == ()

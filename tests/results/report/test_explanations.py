"""A failing frame's recorded explanation, as the report shows it."""

from __future__ import annotations

from typing import Any

from harness.results.report.explanations import ExplanationView, InputChange, explanation_view


def test_inputs_and_provenance_changes_are_kept_with_their_values_as_json() -> None:
    record: dict[str, Any] = {
        "text": "inputs changed: euler_deg.x 10 → 10.5; pivot.z 0 → 0.03",
        "inputs_changed": [
            {"path": "euler_deg.x", "recorded": 10, "current": 10.5},
            {"path": "euler.order", "recorded": "ZXY", "current": "XYZ"},
            {"path": "pivot", "recorded": None, "current": [0, 0, 0.03]},
        ],
        "provenance_changed": ["cpu_model: 'A' -> 'B'"],
    }
    assert explanation_view(record) == ExplanationView(
        text=record["text"],
        inputs=(
            InputChange(path="euler_deg.x", recorded="10", current="10.5"),
            InputChange(path="euler.order", recorded='"ZXY"', current='"XYZ"'),
            InputChange(path="pivot", recorded="null", current="[0, 0, 0.03]"),
        ),
        provenance=("cpu_model: 'A' -> 'B'",),
    )


def test_no_explanation_no_view() -> None:
    assert explanation_view(None) is None
    assert explanation_view({"text": ""}) is None
    assert explanation_view("inputs changed") is None

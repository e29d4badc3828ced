"""A failing frame's recorded explanation, as the report shows it."""

from __future__ import annotations

from typing import Any

import pytest

from harness.results.report.explanations import (
    ExplanationView,
    InputChange,
    PoseView,
    explanation_view,
)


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


def test_a_pose_is_shown_in_figures_and_words() -> None:
    record: dict[str, Any] = {
        "text": "the render shows the cube turned 0.50° …",
        "pose": {
            "angle_deg": 0.5,
            "axis": [0.3, -0.8, 0.52],
            "centre_offset": [0.003, 0.0, -0.004],
            "offset_bound": 2e-4,
            "same_pose": False,
            "matches_frame": "spin/inside_030",
        },
    }
    view = explanation_view(record)
    assert view is not None
    assert view.pose is not None
    assert view.pose.centre_error == pytest.approx(0.005)
    assert view.pose == PoseView(
        angle_deg=0.5,
        centre_error=view.pose.centre_error,
        offset_bound=2e-4,
        turn="0.5°",
        axis="(0.300, −0.800, 0.520)",
        centre_offset="(0.0030, 0.0000, −0.0040) ± 0.0002",
        matches_frame="spin/inside_030",
    )


def test_a_pose_without_an_axis_or_a_centre_says_so_by_leaving_them_out() -> None:
    pose = {"angle_deg": 0.004, "axis": None, "centre_offset": None, "matches_frame": None}
    view = explanation_view({"text": "x", "pose": pose})
    assert view is not None
    assert view.pose is not None
    assert (view.pose.axis, view.pose.centre_offset, view.pose.centre_error) == ("", "", None)
    assert view.pose.matches_frame == ""
    assert explanation_view({"text": "x", "pose": None}) == ExplanationView(text="x")
    assert explanation_view({"text": "x", "pose": {"angle_deg": "many"}}) == ExplanationView(
        text="x"
    )

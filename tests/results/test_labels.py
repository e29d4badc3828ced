"""harness.results.labels: a result and its record in results.json have the same label."""

from __future__ import annotations

import json

from harness.results.labels import record_label
from harness.results.model import CheckResult, FrameResult, Status
from harness.scene.scene import Expect, ImageRef
from harness.scene.tolerance import Tolerance


def test_a_frame_record_is_labelled_as_its_result() -> None:
    result = FrameResult(scene="spin", frame="f030", status=Status.PASS, tolerance=Tolerance())
    assert result.label == "spin/f030"
    assert record_label(json.loads(json.dumps(result.to_dict()))) == result.label


def test_a_check_record_is_labelled_as_its_result() -> None:
    result = CheckResult(
        scene="spin",
        first=ImageRef("f030", "quaternion"),
        second=ImageRef("f030", "euler"),
        expect=Expect.DIFFER,
        status=Status.PASS,
        tolerance=Tolerance(),
    )
    assert result.label == "spin: f030:quaternion differ f030:euler"
    assert record_label(json.loads(json.dumps(result.to_dict()))) == result.label

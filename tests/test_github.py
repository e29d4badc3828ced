"""harness.github: the summary and annotations, from the results document of hand-made results."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from harness.compare import Metrics, Tolerance
from harness.github import error_annotations, markdown, publish
from harness.results import CheckResult, FrameResult, RunResult, SceneResult, Status, run_to_json
from harness.scene import Expect, ImageRef

METRICS = Metrics(
    differing_pixels=12,
    differing_fraction=12 / 65536,
    coverage_mismatch=3,
    max_color_error=200,
    rms=1.25,
    psnr=math.inf,
    ssim=0.99,
    max_depth_error=2e-3,
)


def run_of(script: Path) -> RunResult:
    frame = FrameResult(
        scene="s", frame="f1", status=Status.FAIL, tolerance=Tolerance(), message="50% off | bad\nx"
    )
    good = FrameResult(scene="s", frame="f0", status=Status.PASS, tolerance=Tolerance())
    broken = SceneResult(scene="b", script=str(script.with_name("b.py")), error="b.py:3: no")
    scene = SceneResult(scene="s", script=str(script), frames=(good, frame))
    return RunResult(command="check", scenes=(broken, scene), provenance=None)


def document_of(script: Path) -> dict[str, Any]:
    return run_to_json(run_of(script))


def test_annotations_point_at_the_scene_line_and_escape_the_message(tmp_path: Path) -> None:
    script = tmp_path / "s.py"
    script.write_text("import x\n\n# the scene\nSCENE = make()\n")
    lines = error_annotations(document_of(script))
    assert lines == [
        f"::error file={tmp_path / 'b.py'},line=1,title=harness: b::b.py:3: no",
        f"::error file={script},line=4,title=harness: s/f1::FAIL s/f1: 50%25 off | bad%0Ax",
    ]


def test_the_summary_counts_and_lists_failures_with_their_accept_command(tmp_path: Path) -> None:
    text = markdown(document_of(tmp_path / "s.py"), Path("out"))
    assert text.startswith("## harness check\n\ncheck: 2 frames: 1 passed, 1 failed")
    assert "| frames | 1 | 1 | 0 | 0 | |" in text
    assert "- **error** `b`: b.py:3: no" in text
    assert "| fail | `s/f1` |  | 50% off \\| bad x | `harness accept --from out s/f1` |" in text


def test_a_failing_check_is_listed_with_its_label_and_metrics_and_no_accept_command() -> None:
    first, second = ImageRef("f0", "quaternion"), ImageRef("f0", "matrix")
    check = CheckResult(
        scene="s",
        first=first,
        second=second,
        expect=Expect.AGREE,
        status=Status.FAIL,
        tolerance=Tolerance(),
        metrics=METRICS,
        message="12 pixels differ (> 0)",
    )
    scene = SceneResult(scene="s", script="", checks=(check,))
    document = run_to_json(RunResult(command="check", scenes=(scene,), provenance=None))
    text = markdown(document, Path("out"))
    row = f"| fail | `{check.label}` | {METRICS.summary()} | 12 pixels differ (> 0) |  |"
    assert row in text.splitlines()
    assert "psnr=inf" in row  # results.json holds an infinite PSNR as null
    assert error_annotations(document) == [
        f"::error title=harness: {check.label}::FAIL {check.label}: 12 pixels differ (> 0)"
    ]


def test_a_merged_run_says_how_many_shards_it_came_from(tmp_path: Path) -> None:
    document = {**document_of(tmp_path / "s.py"), "shards": [{}, {}, {}]}
    assert markdown(document, None).startswith("## harness check, merged from 3 shards\n")


def test_annotations_can_be_left_to_the_summary(tmp_path: Path, capsys: Any) -> None:
    summary = tmp_path / "summary.md"
    environ = {"GITHUB_ACTIONS": "true", "GITHUB_STEP_SUMMARY": str(summary)}
    publish(document_of(tmp_path / "s.py"), Path("out"), environ, annotate=False)
    assert "| fail | `s/f1` |" in summary.read_text()
    assert capsys.readouterr().out == ""
    publish(document_of(tmp_path / "s.py"), Path("out"), environ)
    assert capsys.readouterr().out.count("::error ") == 2
    assert summary.read_text().count("## harness check") == 2  # appended, as GitHub expects


def test_nothing_is_written_outside_github_actions(tmp_path: Path, capsys: Any) -> None:
    publish(document_of(tmp_path / "s.py"), Path("out"), environ={})
    publish(document_of(tmp_path / "s.py"), Path("out"), environ={"GITHUB_ACTIONS": "false"})
    assert not list(tmp_path.iterdir())
    assert capsys.readouterr().out == ""

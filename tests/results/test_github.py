"""results.github: the summary and annotations, from the results document of hand-made results."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from harness.judge.compare import Metrics
from harness.results.github import error_annotations, markdown, publish
from harness.results.model import (
    CheckResult,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
    run_to_json,
)
from harness.scene.scene import Expect, ImageRef
from harness.scene.tolerance import Tolerance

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
    assert "| frames | 1 | 1 | 0 | 0 | 0 | |" in text
    assert "- **error** `b`: b.py:3: no" in text
    assert "| fail | `s/f1` |  | 50% off \\| bad x | `harness accept --from out s/f1` |" in text


def mixed_document(script: Path) -> dict[str, Any]:
    """A run with a scene that does not load and every kind of failing frame and check."""

    def frame(name: str, status: Status, message: str = "", **extra: Any) -> FrameResult:
        tolerance = Tolerance()
        return FrameResult(
            scene="s", frame=name, status=status, tolerance=tolerance, message=message, **extra
        )

    def check(frame: str, status: Status, message: str, **extra: Any) -> CheckResult:
        return CheckResult(
            scene="s",
            first=ImageRef(frame, "quaternion"),
            second=ImageRef(frame, "matrix"),
            expect=Expect.AGREE,
            status=status,
            tolerance=Tolerance(),
            message=message,
            **extra,
        )

    frames = (
        frame("f0", Status.PASS),
        frame("f1", Status.FAIL, "50% off | bad\nx"),
        frame("f2", Status.MISSING, "no golden", accept_command="harness update s/f2"),
        frame("f3", Status.FLAKY, "renders differ"),
        frame("f4", Status.ERROR, "not rendered: boom"),
    )
    checks = (
        check("f0", Status.FAIL, "12 pixels differ (> 0)", metrics=METRICS),
        check("f1", Status.MEASURED, "", metrics=METRICS),
        check("f4", Status.ERROR, "not rendered: boom"),
    )
    broken = SceneResult(scene="b", script=str(script.with_name("b.py")), error="b.py:3: no")
    scene = SceneResult(scene="s", script=str(script), frames=frames, checks=checks)
    return run_to_json(RunResult(command="check", scenes=(broken, scene), provenance=None))


def test_the_summary_of_every_kind_of_failure(tmp_path: Path) -> None:
    text = markdown(mixed_document(tmp_path / "s.py"), Path("out"))
    assert text == (
        "## harness check\n"
        "\n"
        "check: 5 frames: 1 passed, 1 failed, 1 flaky, 1 missing, 1 errors; "
        "3 checks: 0 passed, 1 failed, 1 errors, 1 measured; 1 scene errors\n"
        "\n"
        "| | pass | fail | flaky | missing | error | measured |\n"
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n"
        "| frames | 1 | 1 | 1 | 1 | 1 | |\n"
        "| checks | 0 | 1 | | | 1 | 1 |\n"
        "\n"
        "- **error** `b`: b.py:3: no\n"
        "\n"
        "| status | what | metrics | why | accept |\n"
        "| --- | --- | --- | --- | --- |\n"
        "| fail | `s/f1` |  | 50% off \\| bad x | `harness accept --from out s/f1` |\n"
        "| missing | `s/f2` |  | no golden | `harness update s/f2` |\n"
        "| flaky | `s/f3` |  | renders differ | `harness accept --from out s/f3` |\n"
        "| error | `s/f4` |  | not rendered: boom | `harness accept --from out s/f4` |\n"
        "| fail | `s: f0:quaternion agree f0:matrix` | differing=12px (0.018%) max_color=200 "
        "depth=2.00e-03 rms=1.250 psnr=inf ssim=0.99000 | 12 pixels differ (> 0) |  |\n"
        "| error | `s: f4:quaternion agree f4:matrix` |  | not rendered: boom |  |\n"
        "\n"
    )


def test_the_annotations_of_every_kind_of_failure(tmp_path: Path) -> None:
    script = tmp_path / "s.py"
    script.write_text("import x\n\n# the scene\nSCENE = make()\n")
    at = f"file={script},line=4,title=harness: "
    assert error_annotations(mixed_document(script)) == [
        f"::error file={tmp_path / 'b.py'},line=1,title=harness: b::b.py:3: no",
        f"::error {at}s/f1::FAIL s/f1: 50%25 off | bad%0Ax",
        f"::error {at}s/f2::MISSING s/f2: no golden",
        f"::error {at}s/f3::FLAKY s/f3: renders differ",
        f"::error {at}s/f4::ERROR s/f4: not rendered: boom",
        f"::error {at}s: f0:quaternion agree f0:matrix::"
        "FAIL s: f0:quaternion agree f0:matrix: 12 pixels differ (> 0)",
        f"::error {at}s: f4:quaternion agree f4:matrix::"
        "ERROR s: f4:quaternion agree f4:matrix: not rendered: boom",
    ]


def test_a_scene_without_a_script_is_annotated_without_a_file() -> None:
    scene = SceneResult(scene="x", script="", error="no script")
    document = run_to_json(RunResult(command="check", scenes=(scene,), provenance=None))
    assert error_annotations(document) == ["::error title=harness: x::no script"]


def test_a_merged_run_says_how_many_shards_it_came_from(tmp_path: Path) -> None:
    document = {**document_of(tmp_path / "s.py"), "shards": [{}, {}, {}]}
    assert markdown(document, None).startswith("## harness check, merged from 3 shards\n")
    document = {**document_of(tmp_path / "s.py"), "shards": [{}]}
    assert markdown(document, None).startswith("## harness check, merged from 1 shard\n")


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

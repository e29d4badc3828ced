"""harness.results.text: a failure as a headline and details; measured checks as a table."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from harness.judge.compare import Metrics
from harness.judge.explain import Explanation, Moved, PoseChange
from harness.judge.pose import PoseTolerance
from harness.results.model import (
    CheckResult,
    Evidence,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
    run_to_json,
)
from harness.results.text import (
    document_report_lines,
    measured_table,
    problem_lines,
    record_problem_lines,
    report_lines,
)
from harness.scene.scene import Expect, ImageRef
from harness.scene.tolerance import Tolerance
from tests.conftest import Project

METRICS = Metrics(
    differing_pixels=536, differing_fraction=0.00818, coverage_mismatch=0, max_color_error=245,
    rms=11.868, psnr=26.6, ssim=0.97781, max_depth_error=0.577,
)  # fmt: skip


def failed_frame() -> FrameResult:
    return FrameResult(
        scene="spin",
        frame="outside_135",
        status=Status.FAIL,
        tolerance=Tolerance(),
        message="536 pixels differ (> 0)",
        metrics=METRICS,
        evidence=Evidence(golden=Path("g.png"), actual=Path("a.png"), diff=Path("d.png")),
    )


def measured(gap: float) -> CheckResult:
    return CheckResult(
        scene="slerp",
        first=ImageRef("t1", "slerp"),
        second=ImageRef("t1", "nlerp"),
        expect=Expect.MEASURE,
        status=Status.MEASURED,
        tolerance=Tolerance(),
        rotation_gap_deg=gap,
        metrics=METRICS,
    )


def test_a_failure_is_a_headline_and_indented_details() -> None:
    assert problem_lines(failed_frame()) == [
        "FAIL    spin/outside_135",
        "        536 pixels differ (> 0)",
        "        " + METRICS.summary(),
        "        golden       g.png",
        "        actual       a.png",
        "        diff         d.png",
    ]


def test_the_one_line_form_stays_for_the_plugin() -> None:
    line = failed_frame().line()
    assert line.startswith("FAIL    spin/outside_135  differing=536px")
    assert "\n" not in line


def test_measured_checks_are_counted_unless_verbose_and_quiet_leaves_out_notes() -> None:
    scene = SceneResult(
        scene="slerp",
        script="s.py",
        frames=(failed_frame(),),
        checks=(measured(3.4), measured(29.01)),
        notes=("a note",),
    )
    run = RunResult(command="check", scenes=(scene,), provenance=None)
    plain = report_lines(run)
    assert plain[-2:] == [
        "NOTE    slerp: a note",
        "2 measured checks (not judged): shown with --verbose",
    ]
    assert report_lines(run, verbose=True)[-3:] == measured_table([measured(3.4), measured(29.01)])
    assert report_lines(run, quiet=True) == problem_lines(failed_frame())


def test_the_measured_table_aligns_its_columns() -> None:
    table = measured_table([measured(3.4), measured(29.01)])
    assert table[0].split() == ["measured", "gap°", "differ%", "ssim"]
    assert table[1].split() == ["slerp:", "t1:slerp", "~", "t1:nlerp", "3.40", "0.82", "0.9778"]
    assert len({len(row) for row in table}) == 1


def failed_check() -> CheckResult:
    return CheckResult(
        scene="composition",
        first=ImageRef("difference0", "direct"),
        second=ImageRef("difference0", "difference"),
        expect=Expect.AGREE,
        status=Status.FAIL,
        tolerance=Tolerance(),
        message="536 pixels differ (> 0)",
        rotation_gap_deg=0.3,
        metrics=METRICS,
        evidence=Evidence(golden=Path("1.png"), actual=Path("2.png"), diff=Path("d.png")),
    )


def test_a_checks_images_are_labelled_by_the_representations_they_show() -> None:
    """A check compares two representations: neither image is a golden."""
    assert problem_lines(failed_check()) == [
        "FAIL    composition: difference0:direct agree difference0:difference",
        "        536 pixels differ (> 0)",
        "        rotation_gap=0.3000deg  " + METRICS.summary(),
        "        difference0:direct     1.png",
        "        difference0:difference 2.png",
        "        diff                   d.png",
    ]


def test_a_results_record_prints_as_its_result_does() -> None:
    """merge prints the records of results.json, check its typed results: the same lines."""
    for result in (failed_frame(), failed_check()):
        record = json.loads(json.dumps(result.to_dict()))  # as results.json holds it
        assert record_problem_lines(record) == problem_lines(result)


def test_a_results_document_prints_as_its_run_does_but_for_where_measured_checks_are() -> None:
    scene = SceneResult(
        scene="bad\nname",
        script="s.py",
        frames=(failed_frame(),),
        checks=(failed_check(), measured(3.4)),
        notes=("a note",),
        error="cannot load",
    )
    run = RunResult(command="check", scenes=(scene,), provenance=None)
    document = json.loads(json.dumps(run_to_json(run)))
    printed = report_lines(run)
    assert printed[0] == "ERROR   bad\\nname: cannot load"  # the name escaped, one line
    assert document_report_lines(document) == [
        *printed[:-1],
        "1 measured check (not judged): shown in the report",
    ]
    assert printed[-1] == "1 measured check (not judged): shown with --verbose"


def test_a_checks_one_line_form_labels_its_images_by_the_images_they_are() -> None:
    """The pytest plugin's line of a check, like its details: no ``golden=`` for either."""
    line = failed_check().line()
    assert line.endswith("  difference0:direct=1.png  difference0:difference=2.png  diff=d.png")
    assert "golden=" not in line
    assert "actual=" not in line
    same = replace(failed_check(), second=ImageRef("difference0", "direct")).line()
    assert "difference0:direct (first)=1.png  difference0:direct (second)=2.png" in same


def test_a_failure_told_as_a_rotation_says_so_in_its_details() -> None:
    pose = PoseChange(
        angle_deg=0.5,
        axis=(0.3, -0.8, 0.52),
        centre_offset=(0.003, 0.0, -0.004),
        offset_bound=0.0,
        tolerance=PoseTolerance(rotation_deg=1e-3, centre=1e-4),
    )
    why = Explanation(inputs_recorded=True, moved=Moved.CUBE, cube_pixels=536, pose=pose)
    frame = replace(failed_frame(), explanation=why)
    lines = problem_lines(frame)
    assert lines[2] == (
        "        inputs unchanged: the pose differs, so the difference comes from the code; "
        "the render shows the cube turned 0.50° about (0.30, −0.80, 0.52) and its centre "
        "moved by (0.003, 0.000, −0.004) from the golden's pose; moved: cube "
        "(pixels failing on colour, coverage or depth: 536 on the cube)"
    )
    assert record_problem_lines(json.loads(json.dumps(frame.to_dict()))) == lines


def test_a_scene_whose_every_frame_fails_or_is_missing_gets_one_accept_hint(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    """A new scene's frames are all missing: one command accepts them all, not one a frame;
    it works when pasted."""
    import shlex

    from harness.cli import main

    project.write_scene("tiny", [0, 40])
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    out = capsys.readouterr().out
    assert "accept with:" not in out
    (note,) = [line for line in out.splitlines() if "accept them all with:" in line]
    assert note.startswith("NOTE    tiny: every frame failed or is missing; accept them all with: ")
    command = shlex.split(note.partition("accept them all with: ")[2])
    assert command[:2] == ["harness", "accept"]
    assert main(command[1:]) == 0
    assert "accept: 2 added" in capsys.readouterr().out
    project.write_scene("tiny", [0, 40, 90])  # now one frame missing, the others pass
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    out = capsys.readouterr().out
    assert "accept them all" not in out
    assert "accept with: harness accept --from" in out

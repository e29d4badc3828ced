"""harness.results.model: the typed records, their summary, and results.json as a golden document.

The golden documents are runs of a scratch scene set through the real runner
with :class:`tests.fakes.FakeRenderer` (no OpenGL): every frame status (pass,
fail, missing, error), every check status (pass, fail, error, measured) with
agree, differ and measure, a script that does not load, and an update that
adds, changes, keeps and removes goldens, refuses a scene whose check fails
and removes the goldens of a scene whose script is gone.  Machine-specific
paths become ``<tmp>``.  See :mod:`tests.golden_data` to regenerate them.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.judge.compare import Metrics
from harness.judge.explain import Explanation, InputChange, Moved, PoseChange
from harness.judge.pose import PoseTolerance
from harness.results.model import (
    SCHEMA_VERSION,
    CheckResult,
    Evidence,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
    UpdateCounts,
    run_to_json,
    summary_lines,
    write_results,
)
from harness.run.evidence import EvidenceFolder
from harness.run.runner import run_check, run_update
from harness.scene.loader import load_suite
from harness.scene.scene import Expect, ImageRef
from harness.scene.tolerance import Tolerance
from harness.store.golden import GoldenStore, UpdateOutcome
from tests import golden_data
from tests.conftest import Project
from tests.fakes import FAKE_PROVENANCE, FakeRenderer

HEADER = """
from harness.frames import Composed, Pose
from harness.rotations import AxisAngle, Euler
from harness.scene import Scene, agree, differ, measure

AXIS = (1.0, 2.0, 0.5)


def turn(name, angle, axis=AXIS):
    return Pose(name=name, rotation=AxisAngle(axis=axis, angle=angle), pivot=(0.1, 0.0, -0.2))
"""

ALPHA_BEFORE = """
SCENE = Scene(
    name="alpha",
    size=(32, 32),
    description="Alpha: three turns about one axis.\\n\\nThe goldens of the check run.",
    frames=[turn("a000", 0), turn("a040", 40), turn("a070", 70)],
)
"""

# a040 turned further (fail), a100 new (missing), a frame with a zero axis (error)
ALPHA_CHECKED = """
SCENE = Scene(
    name="alpha",
    size=(32, 32),
    description="Alpha: three turns about one axis.\\n\\nThe goldens of the check run.",
    frames=[
        turn("a000", 0),
        turn("a040", 44),
        turn("a070", 70),
        turn("a100", 100),
        turn("zero_axis", 30, axis=(0.0, 0.0, 0.0)),
    ],
    checks=[
        agree("a000", "a000:matrix"),
        agree("a070", "a070:euler"),
        agree("a000", "a070"),
        differ("a000", "a070"),
        differ("a070", "a070:axis_angle"),
        measure("a000", "a040"),
        agree("zero_axis", "a000"),
    ],
    exempt={"a070": "an exemption, as results.json records it"},
    agreement_exempt={"a070": "an agreement exemption, as results.json records it"},
)
"""

# a040 turned further (changed), a070 gone (removed), a100 new (added)
ALPHA_UPDATED = """
SCENE = Scene(
    name="alpha",
    size=(32, 32),
    description="Alpha: three turns about one axis.",
    frames=[turn("a000", 0), turn("a040", 44), turn("a100", 100)],
)
"""

COMPOSED = """
SCENE = Scene(
    name="{name}",
    size=(24, 16),
    frames=[
        Composed(name="ab", first=AxisAngle(axis=(1, 0, 0), angle=50), then=Euler(x=0, y=60, z=0)),
    ],
    checks={checks},
)
"""

BROKEN = "raise ValueError('this script is broken on purpose')\n"


def write(project: Project, file: str, body: str) -> None:
    (project.scenes / f"{file}.py").write_text(HEADER + body, encoding="utf-8")


def normalised(document: Any, root: Path) -> Any:
    """``document`` with every occurrence of the scratch folder written ``<tmp>``."""
    text = json.dumps(document).replace(json.dumps(str(root))[1:-1], "<tmp>")
    return json.loads(text)


@pytest.fixture
def checked(project: Project) -> tuple[RunResult, Project]:
    """Goldens made by ``update`` from one version of the scenes, checked against another
    by a renderer that differs in its GL renderer string."""
    write(project, "alpha", ALPHA_BEFORE)
    write(project, "beta", COMPOSED.format(name="beta", checks="None"))
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    made = run_update(load_suite(project.scenes), [], store, renderer)
    assert made.exit_code == EXIT_OK, summary_lines(made)
    write(project, "alpha", ALPHA_CHECKED)
    write(project, "broken", BROKEN)
    evidence = EvidenceFolder(project.out, golden_root=project.golden)
    evidence.reset()
    elsewhere = FakeRenderer(replace(FAKE_PROVENANCE, gl_renderer="another renderer"))
    return run_check(load_suite(project.scenes), [], store, elsewhere, evidence), project


@pytest.fixture
def updated(project: Project) -> tuple[RunResult, Project]:
    """A second full update: goldens added, changed, unchanged and removed, one scene refused."""
    write(project, "alpha", ALPHA_BEFORE)
    write(project, "gone", COMPOSED.format(name="gone", checks="None"))
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    assert run_update(load_suite(project.scenes), [], store, renderer).exit_code == EXIT_OK
    (project.scenes / "gone.py").unlink()
    write(project, "alpha", ALPHA_UPDATED)
    refused = COMPOSED.format(name="refused", checks='[differ("ab", "ab:matrix")]')
    write(project, "refused", refused)
    return run_update(load_suite(project.scenes), [], store, renderer), project


# ------------------------------------------------------------ golden documents
def test_results_json_of_a_check_is_its_golden_document(
    checked: tuple[RunResult, Project],
) -> None:
    run, project = checked
    path = project.out / "results.json"
    write_results(run, path)
    written = json.loads(path.read_text(encoding="utf-8"))
    assert written == json.loads(json.dumps(run_to_json(run)))
    golden_data.assert_matches_document(normalised(written, project.root), "results.json")


def test_run_to_json_of_an_update_is_its_golden_document(
    updated: tuple[RunResult, Project],
) -> None:
    run, project = updated
    document = normalised(run_to_json(run), project.root)
    golden_data.assert_matches_document(document, "results-update.json")


def test_the_check_run_covers_every_status(checked: tuple[RunResult, Project]) -> None:
    """The golden document is only worth what it covers: say what that is."""
    run, _ = checked
    frames = {f.status for s in run.scenes for f in s.frames}
    checks = {(c.expect, c.status) for s in run.scenes for c in s.checks}
    assert frames == {Status.PASS, Status.FAIL, Status.MISSING, Status.ERROR}
    assert checks >= {
        (Expect.AGREE, Status.PASS),
        (Expect.AGREE, Status.FAIL),
        (Expect.AGREE, Status.ERROR),
        (Expect.DIFFER, Status.PASS),
        (Expect.DIFFER, Status.FAIL),
        (Expect.MEASURE, Status.MEASURED),
    }
    assert [s.scene for s in run.scenes if s.error] == ["broken"]
    assert any(f.fast_path for s in run.scenes for f in s.frames)
    assert any(f.evidence.diff for s in run.scenes for f in s.frames)
    assert any(c.evidence.diff for s in run.scenes for c in s.checks)
    notes = [n for s in run.scenes for n in s.notes]
    assert notes == [
        "goldens were made elsewhere: gl_renderer: 'FakeRenderer (tests/fakes.py)' -> "
        "'another renderer'"
    ]


def test_the_update_run_covers_every_outcome(updated: tuple[RunResult, Project]) -> None:
    run, _ = updated
    by_name = {s.scene: s for s in run.scenes}
    assert by_name["alpha"].updated == UpdateCounts(added=1, changed=1, unchanged=1, removed=1)
    assert by_name["gone"].removed == ("ab",)
    assert by_name["refused"].written is False
    assert by_name["refused"].updated is None
    assert [f.update for f in by_name["refused"].frames] == [None]  # staged, then discarded


def test_normalised_replaces_every_scratch_path(checked: tuple[RunResult, Project]) -> None:
    run, project = checked
    text = json.dumps(normalised(run_to_json(run), project.root))
    assert str(project.root) not in text
    assert "<tmp>/scenes/alpha.py" in text


# ------------------------------------------------------ failures told as a rotation
OSMESA = PoseTolerance(rotation_deg=1e-3, centre=1e-4)  # the audit's, for OSMesa's frames
MOVED_CUBE = {"moved": Moved.CUBE, "cube_pixels": 594}


def told(pose: PoseChange | None, **explanation: Any) -> Explanation:
    return Explanation(**{"inputs_recorded": True, **MOVED_CUBE, "pose": pose, **explanation})


def turn(angle: float, axis: tuple[float, float, float] | None, **change: Any) -> PoseChange:
    values = {"centre_offset": (0.0, 0.0, 0.0), "offset_bound": 0.0, **change}
    return PoseChange(angle_deg=angle, axis=axis, tolerance=OSMESA, **values)


#: Every way a failure is told as a rotation, by a name that says what it shows.
TOLD_AS_A_ROTATION = {
    "a code regression turns and moves the cube": told(
        turn(0.5, (0.3, -0.8, 0.52), centre_offset=(0.003, 0.0, -0.004))
    ),
    "a sequence off by one shows another frame's golden": told(
        turn(
            15.0,
            (0.4364, 0.8729, 0.2182),
            centre_offset=(0.006, -0.015, 0.048),
            matches_frame="spin/inside_030",
        ),
        inputs_changed=(InputChange(path="axis_angle.angle_deg", recorded=30, current=45),),
    ),
    "a turn too small for its axis": told(
        turn(0.0042, None, centre_offset=(0.0, 0.0, 0.0), offset_bound=1.9e-4)
    ),
    "a centre moved by less than a thousandth": told(
        turn(0.0003, None, centre_offset=(0.0005, -0.0001, 0.0), offset_bound=3e-5)
    ),
    "a turn whose centre cannot be compared": told(turn(2.0, (0.0, 1.0, 0.0), centre_offset=None)),
    "a turn about the centre": told(turn(1.25, (-0.6, 0.0, 0.8))),
    "a move two-face views leave uncertain": told(
        turn(0.5, (0.44, 0.87, 0.22), centre_offset=(0.0017, 0.0, -0.0008), offset_bound=1.2e-3),
        inputs_changed=(InputChange(path="axis_angle.angle_deg", recorded=40, current=40.5),),
    ),
    "the golden's pose in other colours": told(
        turn(0.00004, None, centre_offset=(1e-6, 0.0, -2e-6), offset_bound=1e-4),
        provenance_changed=("gl_renderer: 'A' -> 'B'",),
    ),
    "the golden's orientation, its centre unknown": told(turn(0.0002, None, centre_offset=None)),
    "too little of the cube to read a pose": told(None),
}


def test_failures_told_as_a_rotation_are_their_golden_document() -> None:
    """The explanation's words and figures as ``results.json`` holds them (a results
    document of its own, one failing frame per way of telling), and as every other view
    says them: the pytest line, the CLI's details and the report all show its text."""
    frames = tuple(
        frame(Status.FAIL, name.replace(" ", "_").replace("'", ""), explanation=why)
        for name, why in TOLD_AS_A_ROTATION.items()
    )
    run = RunResult(
        command="check",
        scenes=(SceneResult(scene="s", script="", frames=frames, declared=len(frames)),),
        provenance=None,
    )
    for result in frames:
        assert result.explanation is not None
        assert result.line().endswith(f"  {result.explanation.text()}")
    golden_data.assert_matches_document(run_to_json(run), "results-told-as-a-rotation.json")


def test_an_unchanged_input_and_a_pose_difference_blame_the_code() -> None:
    regression = TOLD_AS_A_ROTATION["a code regression turns and moves the cube"]
    assert regression.text().startswith(
        "inputs unchanged: the pose differs, so the difference comes from the code; "
        "the render shows the cube turned 0.50° about (0.30, −0.80, 0.52) and its centre "
        "moved by (0.003, 0.000, −0.004) from the golden's pose; moved: cube"
    )
    recoloured = TOLD_AS_A_ROTATION["the golden's pose in other colours"]
    assert recoloured.text().startswith(
        "inputs unchanged: the difference comes from the code or the renderer; "
        "the render shows the cube in the golden's pose (within 0.001° and 0.0001)"
    )


def test_the_pose_record_holds_the_figures_and_the_frame_it_shows() -> None:
    off_by_one = TOLD_AS_A_ROTATION["a sequence off by one shows another frame's golden"].pose
    assert off_by_one is not None
    assert off_by_one.to_dict() == {
        "angle_deg": 15.0,
        "axis": [0.4364, 0.8729, 0.2182],
        "centre_offset": [0.006, -0.015, 0.048],
        "offset_bound": 0.0,
        "same_pose": False,
        "matches_frame": "spin/inside_030",
    }
    assert off_by_one.text().endswith("; it shows the pose of spin/inside_030's golden")
    assert told(None).to_dict()["pose"] is None


# --------------------------------------------------------------- regeneration
def test_regeneration_is_off_unless_asked(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(golden_data.REGENERATE, raising=False)
    monkeypatch.setenv("CI", "true")
    assert golden_data.regenerating() is False
    monkeypatch.delenv("CI")
    monkeypatch.setenv(golden_data.REGENERATE, "0")
    assert golden_data.regenerating() is False
    monkeypatch.setenv(golden_data.REGENERATE, "1")
    assert golden_data.regenerating() is True


def test_regeneration_is_refused_under_ci(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(golden_data.REGENERATE, "1")
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="never rewritten"):
        golden_data.regenerating()


@pytest.mark.parametrize(
    ("expected", "actual", "difference"),
    [
        ({"a": 1, "b": 2}, {"b": 2, "a": 1}, "$: keys ['a', 'b'] != ['b', 'a']"),
        ({"a": [1, 2]}, {"a": [1]}, "$.a: 2 items != 1 items"),
        ({"a": 1.0}, {"a": 1.0 + 1e-6}, "$.a: 1.0 != 1.000001"),
        ({"a": 1}, {"a": True}, "$.a: 1 != True"),
        ({"a": "x"}, {"a": None}, "$.a: 'x' != None"),
    ],
)
def test_documents_differ_by_keys_order_lengths_types_and_values(
    expected: Any, actual: Any, difference: str
) -> None:
    assert list(golden_data.differences_between(expected, actual)) == [difference]


def test_documents_agree_within_the_float_tolerance() -> None:
    expected = {"ssim": 0.9, "gap": 0.0, "names": ["a"], "psnr": None}
    actual = {"ssim": 0.9 * (1 + 1e-12), "gap": 1e-12, "names": ["a"], "psnr": None}
    assert list(golden_data.differences_between(expected, actual)) == []


# ------------------------------------------------------------------- records
TOLERANCE = Tolerance()
METRICS = Metrics(
    differing_pixels=3,
    differing_fraction=0.75,
    coverage_mismatch=1,
    max_color_error=40,
    rms=2.5,
    psnr=math.inf,
    ssim=0.5,
    max_depth_error=0.25,
)


def frame(status: Status, name: str = "f", **extra: Any) -> FrameResult:
    return FrameResult(scene="s", frame=name, status=status, tolerance=TOLERANCE, **extra)


def check(status: Status, expect: Expect = Expect.AGREE, **extra: Any) -> CheckResult:
    return CheckResult(
        scene="s",
        first=ImageRef("f", "quaternion"),
        second=ImageRef("g", "matrix"),
        expect=expect,
        status=status,
        tolerance=TOLERANCE,
        **extra,
    )


def test_records_serialise_typed_values_as_strings_in_declaration_order() -> None:
    record = check(Status.FAIL, metrics=METRICS, evidence=Evidence(diff=Path("d.png"))).to_dict()
    assert list(record) == [
        "scene", "first", "second", "expect", "status", "tolerance", "message", "identical",
        "rotation_gap_deg", "metrics", "evidence",
    ]  # fmt: skip
    assert (record["first"], record["second"], record["expect"]) == (
        "f:quaternion",
        "g:matrix",
        "agree",
    )
    assert record["status"] == "fail"
    assert record["metrics"]["psnr"] is None  # JSON has no infinity
    assert record["evidence"] == {
        "golden": None,
        "actual": None,
        "diff": "d.png",
        "actual_depth": None,
        "golden_depth": None,
        "actual_hashes": None,
    }
    assert record["tolerance"] == {
        "color_threshold": 8,
        "max_differing_pixels": 0,
        "max_depth_error": 1e-4,
    }
    updated = frame(Status.PASS, update=UpdateOutcome.CHANGED).to_dict()
    assert updated["update"] == "changed"
    assert list(updated)[-5:] == [
        "update",
        "explanation",
        "accept_command",
        "inputs",
        "cross_rule",
    ]
    assert frame(Status.PASS).to_dict()["update"] is None


def test_lines_show_status_label_metrics_reason_and_evidence() -> None:
    line = frame(
        Status.FAIL, message="3 pixels differ (> 0)", metrics=METRICS,
        evidence=Evidence(actual=Path("out/f.actual.png")),
    ).line()  # fmt: skip
    assert line.startswith("FAIL    s/f  differing=3px (75.000%) max_color=40 ")
    assert line.endswith("  3 pixels differ (> 0)  actual=out/f.actual.png")
    gap = check(Status.MEASURED, Expect.MEASURE, rotation_gap_deg=1.5).line()
    assert gap == "MEASURED s: f:quaternion measure g:matrix  rotation_gap=1.5000deg"
    same = check(Status.PASS, rotation_gap_deg=0.0, identical=True).line()
    assert same == "PASS    s: f:quaternion agree g:matrix"


def test_check_names_its_two_frames() -> None:
    assert check(Status.PASS).frames == ("f", "g")


@pytest.mark.parametrize(
    ("scene", "failed"),
    [
        (SceneResult(scene="s", script="s.py"), False),
        (SceneResult(scene="s", script="s.py", error="does not load"), True),
        (SceneResult(scene="s", script="s.py", frames=(frame(Status.PASS),)), False),
        (SceneResult(scene="s", script="s.py", frames=(frame(Status.MISSING),)), True),
        (SceneResult(scene="s", script="s.py", frames=(frame(Status.ERROR),)), True),
        (SceneResult(scene="s", script="s.py", checks=(check(Status.MEASURED),)), False),
        (SceneResult(scene="s", script="s.py", checks=(check(Status.FAIL),)), True),
    ],
)
def test_a_scene_fails_on_an_error_or_any_failing_status(scene: SceneResult, failed: bool) -> None:
    assert scene.failed is failed
    run = RunResult(command="check", scenes=(scene,), provenance=None)
    assert run.exit_code == (EXIT_FAILED if failed else EXIT_OK)


def test_update_counts_tally_outcomes_and_add_up() -> None:
    outcomes = [UpdateOutcome.ADDED, None, UpdateOutcome.UNCHANGED, UpdateOutcome.ADDED]
    counts = UpdateCounts.of(outcomes, removed=2)
    assert counts == UpdateCounts(added=2, changed=0, unchanged=1, removed=2)
    total = counts + UpdateCounts(changed=5, removed=1)
    assert total.to_dict() == {"added": 2, "changed": 5, "unchanged": 1, "removed": 3}
    assert total.summary() == "2 added, 5 changed, 1 unchanged, 3 removed"


def test_a_scene_counts_its_update_only_when_written() -> None:
    frames = (
        frame(Status.PASS, "a", update=UpdateOutcome.ADDED),
        frame(Status.PASS, "b", update=UpdateOutcome.UNCHANGED),
    )
    kept = SceneResult(scene="s", script="s.py", frames=frames)
    assert kept.updated is None
    assert kept.to_dict()["updated"] is None
    written = SceneResult(scene="s", script="s.py", frames=frames, written=True, removed=("c",))
    assert written.updated == UpdateCounts(added=1, unchanged=1, removed=1)
    record = written.to_dict()
    assert record["updated"] == {"added": 1, "changed": 0, "unchanged": 1, "removed": 1}
    assert record["removed"] == ["c"]


def test_scene_record_ends_with_its_description_exemptions_and_declaration_line(
    tmp_path: Path,
) -> None:
    script = tmp_path / "s.py"
    script.write_text('"""What s shows."""\n\nfrom x import y\n\nSCENE = y(\n    name="s",\n)\n')
    record = SceneResult(scene="s", script=str(script), description="What s shows.").to_dict()
    assert list(record)[-4:] == ["description", "exempt", "agreement_exempt", "line"]
    assert record["line"] == 5  # the SCENE = line
    assert SceneResult(scene="s", script=str(tmp_path / "gone.py")).to_dict()["line"] == 1
    assert record["description"] == "What s shows."
    assert record["status"] == "pass"
    assert SceneResult(scene="s", script="", error="x").to_dict()["status"] == "error"


def mixed_run(command: str) -> RunResult:
    return RunResult(
        command=command,
        scenes=(
            SceneResult(
                scene="s",
                script="s.py",
                frames=(frame(Status.PASS, "a"), frame(Status.FAIL, "b"), frame(Status.MISSING)),
                checks=(check(Status.PASS), check(Status.MEASURED), check(Status.ERROR)),
            ),
            SceneResult(scene="t", script="t.py", error="does not load"),
        ),
        provenance=FAKE_PROVENANCE,
    )


def test_counts_count_every_status_that_can_occur() -> None:
    assert mixed_run("check").counts() == {
        "frames": {"pass": 1, "fail": 1, "missing": 1, "error": 0, "flaky": 0},
        "checks": {"pass": 1, "fail": 0, "error": 1, "measured": 1},
        "scenes": {"total": 2, "error": 1},
    }


def test_summary_of_a_check() -> None:
    assert summary_lines(mixed_run("check")) == [
        "check: 3 frames: 1 passed, 1 failed, 1 missing, 0 errors; "
        "3 checks: 1 passed, 0 failed, 1 errors, 1 measured; 1 scene errors"
    ]


def test_summary_of_an_update_lists_written_scenes_then_the_total() -> None:
    def written(name: str, *outcomes: UpdateOutcome, removed: tuple[str, ...] = ()) -> SceneResult:
        frames = tuple(frame(Status.PASS, f"f{i}", update=o) for i, o in enumerate(outcomes))
        return SceneResult(scene=name, script="", frames=frames, written=True, removed=removed)

    run = RunResult(
        command="update",
        scenes=(
            written("a", UpdateOutcome.ADDED, UpdateOutcome.CHANGED),
            SceneResult(scene="b", script="b.py", checks=(check(Status.FAIL),)),
            written("c", UpdateOutcome.UNCHANGED, removed=("x", "y")),
        ),
        provenance=None,
    )
    assert summary_lines(run) == [
        "ADDED   s/f0",
        "CHANGED s/f1  the old golden could not be read",
        "REMOVED c/x",
        "REMOVED c/y",
        "updated a: 1 added, 1 changed, 0 unchanged, 0 removed",
        "updated c: 0 added, 0 changed, 1 unchanged, 2 removed",
        "update: 1 added, 1 changed, 1 unchanged, 2 removed; 1 scenes not written",
    ]


def test_run_to_json_has_the_schema_header() -> None:
    document = run_to_json(mixed_run("check"))
    assert list(document) == [
        "schema", "command", "exit_code", "summary", "provenance", "scenes", "work", "orphans",
        "orphans_allowed",
    ]  # fmt: skip
    assert document["schema"] == SCHEMA_VERSION
    assert document["exit_code"] == EXIT_FAILED
    assert document["provenance"] == FAKE_PROVENANCE.to_dict()
    empty = run_to_json(RunResult(command="check", scenes=(), provenance=None))
    assert empty["provenance"] is None
    assert empty["exit_code"] == EXIT_OK


def test_write_results_replaces_the_file_whole(tmp_path: Path) -> None:
    path = tmp_path / "results.json"
    path.write_text("old", encoding="utf-8")
    write_results(mixed_run("check"), path)
    assert json.loads(path.read_text(encoding="utf-8")) == json.loads(
        json.dumps(run_to_json(mixed_run("check")))
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]

"""The ``harness`` command, driven in process through ``main(argv)``."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from harness.cli import main
from harness.files.image_files import read_png, write_png
from harness.scene.loader import Suite
from tests.conftest import ROOT, Project


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def problem(out: str, headline: str) -> list[str]:
    """A problem as printed: its headline and the indented lines under it."""
    lines = out.splitlines()
    start = lines.index(headline)
    block = [lines[start]]
    for line in lines[start + 1 :]:
        if not line.startswith(" "):
            break
        block.append(line)
    return block


# ---------------------------------------------------------------- list
def test_list_shows_every_scene(capsys: pytest.CaptureFixture[str], suite: Suite) -> None:
    status, out, _ = run(capsys, "list")
    assert status == 0
    listed = [line.split()[0] for line in out.splitlines()]
    assert listed == list(suite.names)


def test_list_shows_the_first_line_of_each_description(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script(
        "told",
        """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene

        SCENE = Scene(name="told", description="  What it shows.\\n\\nMore detail.\\n",
                      frames=[Pose(name="a", rotation=AxisAngle(axis=(1, 0, 0), angle=5))])
        """,
    )
    project.write_scene("untold")
    status, out, _ = run(capsys, "list", "--scenes", str(project.scenes))
    assert status == 0, out
    told, untold = out.splitlines()
    assert told.endswith("[axis_angle, euler, matrix, quaternion]  What it shows.")
    assert untold.endswith("[axis_angle, euler, matrix, quaternion]")


# --------------------------------------------------------------- check
@pytest.mark.slow
def test_check_passes_on_the_committed_goldens(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    status, out, _ = run(capsys, "check", "spin", "double_cover", "--out", str(tmp_path / "out"))
    assert status == 0, out
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    assert results["schema"] == 1
    assert results["exit_code"] == 0
    assert results["summary"]["frames"] == {
        "pass": 54,
        "fail": 0,
        "missing": 0,
        "error": 0,
        "flaky": 0,
    }
    frame = results["scenes"][1]["frames"][0]
    assert set(frame) == {
        "scene",
        "frame",
        "status",
        "message",
        "fast_path",
        "metrics",
        "tolerance",
        "evidence",
        "update",
        "explanation",
        "accept_command",
        "inputs",
        "cross_rule",
    }
    assert list(frame)[-4:] == ["explanation", "accept_command", "inputs", "cross_rule"]
    assert frame["cross_rule"] is None  # the goldens' backend renders: the strict rule
    assert results["scenes"][1]["exempt"] == {}
    assert frame["fast_path"] is True
    assert results["provenance"]["backend"] == "osmesa"


def test_missing_golden_fails_with_the_command_that_creates_it(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert "MISSING tiny/a000" in out
    assert "harness update tiny" in out
    assert (project.out / "tiny" / "a000.actual.png").is_file()
    assert not project.golden.exists()  # check never creates goldens


def test_update_then_check_round_trip(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    project.write_scene("tiny")
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0
    assert "update: 3 added, 0 changed, 0 unchanged, 0 removed" in out
    assert sorted(p.name for p in (project.golden / "tiny").iterdir()) == [
        "a000.depth.exr", "a000.png", "a040.depth.exr", "a040.png",
        "a090.depth.exr", "a090.png", "manifest.json",
    ]  # fmt: skip
    png = (project.golden / "tiny" / "a040.png").read_bytes()
    assert b"tEXt" not in png  # a golden holds its pixels alone: nothing of the machine
    assert b"iTXt" not in png
    manifest = json.loads((project.golden / "tiny" / "manifest.json").read_text())
    assert manifest["frames"]["a040"]["inputs"]["axis_angle"]["angle_deg"] == 40
    assert sorted(manifest["provenance"]) == ["backend", "gl_renderer"]
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 0, out


def test_check_keeps_its_render_process_for_the_next_command_unless_it_ends_the_process(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    """In-process (tests, embedding callers), the next ``check`` reuses a warm child; the
    ``harness`` command lets it go as soon as its last render is done."""
    from harness.render.render_process import render_process

    project.write_scene("tiny")
    assert run(capsys, "update", *project.args())[0] == 0
    shared = render_process("osmesa")
    assert run(capsys, "check", *project.args("--out", str(project.out)))[0] == 0
    kept = shared._child
    assert kept is not None
    assert kept.process.poll() is None
    assert main(["check", *project.args("--out", str(project.out))], whole_process=True) == 0
    assert shared._child is None  # let go: killed, and reaped when the command's process ends
    assert kept.process in shared._unreaped
    capsys.readouterr()


def test_update_rewrites_only_what_changed_and_removes_what_is_gone(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40, 90])
    assert main(["update", *project.args()]) == 0
    before = project.snapshot()
    stamps = {p: p.stat().st_mtime_ns for p in (project.golden / "tiny").iterdir()}
    capsys.readouterr()

    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0
    assert "update: 0 added, 0 changed, 3 unchanged, 0 removed" in out
    assert project.snapshot() == before
    assert stamps == {p: p.stat().st_mtime_ns for p in stamps}

    project.write_scene("tiny", [0, 45, 180])  # a040 -> a045 (new), a090 removed, a180 added
    _, out, _ = run(capsys, "update", *project.args())
    assert "update: 2 added, 0 changed, 1 unchanged, 2 removed" in out
    named = [line for line in out.splitlines() if line.split()[0] in ("ADDED", "REMOVED")]
    assert named == [
        "ADDED   tiny/a045",
        "ADDED   tiny/a180",
        "REMOVED tiny/a040",
        "REMOVED tiny/a090",
    ]
    names = sorted(p.name for p in (project.golden / "tiny").glob("*.png"))
    assert names == ["a000.png", "a045.png", "a180.png"]
    manifest = json.loads((project.golden / "tiny" / "manifest.json").read_text())
    assert sorted(manifest["frames"]) == ["a000", "a045", "a180"]


def test_update_rewrites_a_golden_whose_pixels_changed(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    golden = project.golden / "tiny" / "a040.png"
    color = read_png(golden)
    write_png(golden, np.ascontiguousarray(255 - color))  # someone damaged it
    capsys.readouterr()
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0
    assert "update: 0 added, 1 changed, 2 unchanged, 0 removed" in out
    assert main(["check", *project.args("--out", str(project.out))]) == 0


def test_update_of_one_frame_writes_only_that_frame(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40, 90])
    assert main(["update", *project.args()]) == 0
    source = project.scenes / "tiny.py"
    source.write_text(
        source.read_text()
        .replace("angle=angle", "angle=angle + (1 if angle in (40, 90) else 0)")
        .replace("[0, 40, 90]", "[0, 40, 90, 120]")
    )
    before = project.snapshot()
    manifest_before = json.loads((project.golden / "tiny" / "manifest.json").read_text())
    capsys.readouterr()
    status, out, _ = run(capsys, "update", "tiny/a040", "tiny/a120", *project.args())
    assert status == 0, out
    assert "ADDED   tiny/a120" in out
    assert "CHANGED tiny/a040  against the old golden: differing=" in out
    assert "update: 1 added, 1 changed, 0 unchanged, 0 removed" in out
    after = project.snapshot()
    for name in ("a000.png", "a000.depth.exr", "a090.png", "a090.depth.exr"):
        assert after[f"tiny/{name}"] == before[f"tiny/{name}"]
    assert after["tiny/a040.png"] != before["tiny/a040.png"]
    manifest = json.loads((project.golden / "tiny" / "manifest.json").read_text())
    assert sorted(manifest["frames"]) == ["a000", "a040", "a090", "a120"]
    for name in ("a000", "a090"):
        assert manifest["frames"][name] == manifest_before["frames"][name]
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert [line.split()[1] for line in out.splitlines() if line.startswith("FAIL")] == [
        "tiny/a090"
    ]


def test_update_of_one_frame_refuses_when_a_check_involving_it_fails(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    source = """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene, agree, differ

        SCENE = Scene(
            name="pairs",
            size=(64, 64),
            frames=[Pose(name=n, rotation=AxisAngle(axis=(0, 1, 0), angle=a))
                    for n, a in [("a", 10), ("b", 20), ("c", 30)]],
            checks=[differ("a", "b"), agree("b", "c")],  # b and c do not agree
        )
        """
    project.write_script("pairs", source)
    status, out, _ = run(capsys, "update", "pairs/c", *project.args())
    assert status == 1
    assert "FAIL    pairs: b:quaternion agree c:quaternion" in out
    assert "goldens not written" in out
    assert not (project.golden / "pairs").exists()
    status, out, _ = run(capsys, "update", "pairs/a", *project.args())  # a's check holds
    assert status == 0, out
    assert sorted(p.name for p in (project.golden / "pairs").glob("*.png")) == ["a.png"]
    status, _, err = run(capsys, "update", "pairs/z", *project.args())
    assert status == 2
    assert "scene 'pairs' has no frame 'z'; its frames: a, b, c" in err


def test_measured_and_failing_checks_keep_both_images_and_their_diff(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script(
        "pairs",
        """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene, agree, measure

        SCENE = Scene(
            name="pairs",
            size=(64, 64),
            frames=[Pose(name=n, rotation=AxisAngle(axis=(0, 1, 0), angle=a))
                    for n, a in [("a", 10), ("b", 20)]],
            checks=[measure("a", "b"), agree("a", "b:matrix"), agree("a", "a:matrix")],
        )
        """,
    )
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    capsys.readouterr()
    results = json.loads((project.out / "results.json").read_text())
    checks = {c["second"]: c for c in results["scenes"][0]["checks"]}
    for second, status in (("b:quaternion", "measured"), ("b:matrix", "fail")):
        assert checks[second]["status"] == status
        evidence = checks[second]["evidence"]
        first, other = read_png(Path(evidence["golden"])), read_png(Path(evidence["actual"]))
        assert not np.array_equal(first, other)
        assert Path(evidence["diff"]).is_file()
    assert checks["a:matrix"]["evidence"]["actual"] is None  # a pass keeps nothing


def test_a_regression_fails_with_evidence(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40, 90])
    assert main(["update", *project.args()]) == 0
    # The scene now renders 41° where the golden holds 40°, under the old frame name.
    source = project.scenes / "tiny.py"
    source.write_text(
        source.read_text().replace("angle=angle", "angle=angle + (1 if angle == 40 else 0)")
    )
    before = project.snapshot()
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    headline, *details = problem(out, "FAIL    tiny/a040")
    assert headline == "FAIL    tiny/a040"
    assert all(line.startswith(" " * 8) for line in details)
    text = "\n".join(details)
    assert "differing=" in text
    assert "ssim=" in text
    assert "pixels differ" in text
    for name in ("a040.actual.png", "a040.expected.png", "a040.diff.png"):
        assert (project.out / "tiny" / name).is_file()
        assert str(project.out / "tiny" / name) in text or name.endswith("expected.png")
    assert project.snapshot() == before  # never into golden/
    results = json.loads((project.out / "results.json").read_text())
    failed = [f for f in results["scenes"][0]["frames"] if f["status"] == "fail"]
    assert [f["frame"] for f in failed] == ["a040"]
    assert failed[0]["metrics"]["differing_pixels"] > 0


def test_a_failure_notes_how_this_renderer_differs_from_the_goldens(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40])
    assert main(["update", *project.args()]) == 0
    manifest_path = project.golden / "tiny" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    manifest["provenance"]["gl_renderer"] = "Some Other Renderer"
    manifest_path.write_text(json.dumps(manifest))
    source = project.scenes / "tiny.py"
    source.write_text(source.read_text().replace("angle=angle", "angle=angle + 1"))
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert "NOTE    tiny: goldens were made elsewhere: gl_renderer: 'Some Other Renderer' ->" in out
    first = out.splitlines()[0]  # said first, before any scene is done
    assert first.startswith(
        "NOTE    this renderer is not the one that made the goldens of tiny: "
        "gl_renderer: 'Some Other Renderer' -> "
    )
    status, out, _ = run(capsys, "check", "-j", "2", *project.args("--out", str(project.out)))
    assert out.splitlines()[0] == first


def test_an_interrupted_update_leaves_nothing_behind(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    leftover = project.golden / "tiny" / ".staged-a040.png"
    leftover.write_bytes(b"half written")
    assert main(["check", *project.args("--out", str(project.out))]) == 0  # ignored by check
    assert main(["update", *project.args()]) == 0
    assert not leftover.exists()
    capsys.readouterr()


def test_corrupt_golden_is_an_error_naming_the_file(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    damaged = project.golden / "tiny" / "a040.png"
    damaged.write_bytes(damaged.read_bytes()[:60])
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    _, *details = problem(out, "ERROR   tiny/a040")
    assert str(damaged) in details[0]


def test_golden_of_the_wrong_size_is_an_error_naming_the_file(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    wrong = project.golden / "tiny" / "a000.png"
    write_png(wrong, np.zeros((32, 32, 3), np.uint8))
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert f"{wrong}: golden is 32x32, the scene renders 64x64" in out


def test_broken_script_is_reported_and_the_others_still_run(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    project.write_script("broken", "SCENE = (\n")
    project.write_script("raises", "raise RuntimeError('no cube today')\n")
    assert main(["update", "tiny", *project.args()]) == 0
    capsys.readouterr()
    status, out, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert "broken.py:1: does not parse" in out
    assert "raises.py:1: raised RuntimeError: no cube today" in out
    assert "3 frames: 3 passed" in out
    assert "Traceback" not in out + err


def test_update_refuses_to_bless_a_scene_whose_checks_fail(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script(
        "contradiction",
        """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene, differ

        SCENE = Scene(
            name="contradiction",
            size=(64, 64),
            frames=[Pose(name="a", rotation=AxisAngle(axis=(0, 1, 0), angle=30))],
            checks=[differ("a", "a:matrix")],  # the two paths agree, so this cannot hold
        )
        """,
    )
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 1
    assert "goldens not written" in out
    assert not (project.golden / "contradiction").exists()


def test_nan_or_zero_axis_is_an_error_naming_scene_and_frame(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script(
        "bad_axes",
        """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene

        SCENE = Scene(
            name="bad_axes",
            size=(64, 64),
            frames=[
                Pose(name="good", rotation=AxisAngle(axis=(0, 1, 0), angle=30)),
                Pose(name="zero", rotation=AxisAngle(axis=(0, 0, 0), angle=30)),
                Pose(name="nan", rotation=AxisAngle(axis=(0, 1, 0), angle=float("nan"))),
            ],
        )
        """,
    )
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 1
    assert "bad_axes/zero: axis: axis must have non-zero length" in out
    assert "bad_axes/nan: angle: components must be finite" in out
    assert not (project.golden / "bad_axes").exists()


def test_unknown_scene_exits_2_and_lists_the_known_ones(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "check", "nope")
    assert status == 2
    assert "unknown scene 'nope'" in err
    assert "spin" in err
    assert "gimbal_lock" in err


def test_scene_name_that_would_escape_golden_is_rejected(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("../escape", file="escape")
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 1
    assert "scene name '../escape' is not allowed" in out
    assert not (project.root / "escape").exists()
    assert not project.golden.exists()


def test_no_scenes_exits_2(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    status, _, err = run(capsys, "check", *project.args())
    assert status == 2
    assert "no scene scripts" in err


def test_out_inside_golden_is_refused(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    project.write_scene("tiny")
    project.golden.mkdir()
    status, _, err = run(capsys, "check", *project.args("--out", str(project.golden / "evidence")))
    assert status == 2
    assert "never written inside the golden folder" in err


def test_out_folder_of_someone_elses_is_not_wiped(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    precious = project.root / "mine" / "thesis.tex"
    precious.parent.mkdir()
    precious.write_text("do not delete")
    status, _, err = run(capsys, "check", *project.args("--out", str(precious.parent)))
    assert status == 2
    assert "not made by harness" in err
    assert precious.read_text() == "do not delete"


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert main(["check", "--backend", "vulkan"]) == 2
    assert main(["render", "spin"]) == 2  # --out is required
    capsys.readouterr()


# -------------------------------------------------------------- audit
@pytest.mark.slow
def test_audit_proves_every_committed_golden_shows_its_pose_and_prints_each_scenes_worst(
    capsys: pytest.CaptureFixture[str], suite: Suite
) -> None:
    status, out, _ = run(
        capsys, "audit", "--scenes", str(ROOT / "scenes"), "--golden", str(ROOT / "golden")
    )
    assert status == 0, out
    assert "REFUSED" not in out
    poses = {
        line.split()[1].rstrip(":"): line for line in out.splitlines() if line.startswith("POSE")
    }
    assert sorted(poses) == sorted(suite.names)
    for line in poses.values():
        found = re.search(r"read back within (\S+)° \(\S+\) and (\S+) \(\S+\) of the poses", line)
        assert found, line
        angle, centre = float(found[1]), float(found[2])
        assert angle < 1e-3, line  # the rotation within 0.001°
        assert centre < 1e-4, line  # the centre within 1e-4
        assert line.endswith(("face", "faces")), line


# -------------------------------------------------------------- render
def test_render_writes_every_frame(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    project.write_scene("tiny")
    out = project.root / "renders"
    status, text, _ = run(
        capsys,
        "render",
        "tiny",
        "--out",
        str(out),
        "--scenes",
        str(project.scenes),
        "--all-representations",
    )
    assert status == 0
    assert "render: 12 images written" in text
    assert (out / "a040.png").is_file()
    assert (out / "a040.euler.png").is_file()
    first = read_png(out / "a040.png")
    second = read_png(out / "a040.matrix.png")
    assert np.array_equal(first, second)


def test_internal_errors_are_one_line_not_a_traceback(
    capsys: pytest.CaptureFixture[str], project: Project, monkeypatch: pytest.MonkeyPatch
) -> None:
    project.write_scene("tiny")

    def explode(*args: object, **kwargs: object) -> None:
        raise RuntimeError("simulated")

    monkeypatch.setattr("harness.run.dispatch.run_suite", explode)
    status, out, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 2
    assert "internal error: RuntimeError: simulated" in err
    assert "Traceback" not in out + err
    assert os.environ.get("PYOPENGL_PLATFORM") == "osmesa"


# ---------------------------------------------------------------- the end of the process
@pytest.mark.slow
def test_the_command_ends_its_process_with_main_s_status_and_all_of_its_output(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    """``python -m harness`` skips the interpreter's teardown (:func:`end_process`): what
    it printed into a pipe (block-buffered) still arrives whole, and its status is main's."""
    for angles, name in (([0, 40, 90], "spin"), ([0, 10, 20, 30], "turn")):
        project.write_scene(name, angles)
    environment = {**os.environ, "PYTHONPATH": str(ROOT)}
    absent = str(project.root / "absent")
    for argv in (["list", "--frames", *project.args()], ["check", "--scenes", absent]):
        expected = run(capsys, *argv)
        done = subprocess.run(
            [sys.executable, "-m", "harness", *argv],
            capture_output=True,
            text=True,
            env=environment,
            check=False,
        )
        assert (done.returncode, done.stdout, done.stderr) == expected
        assert expected[1] or expected[2]  # something was printed, and arrived
    assert expected[0] == 2  # the second command is refused: a status other than 0 survives


def test_the_command_s_process_keeps_freed_memory_then_runs_main_and_ends(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import harness.cli as cli

    calls: list[str] = []

    def keep() -> bool:
        calls.append("heap")
        return True

    monkeypatch.setattr(cli, "keep_freed_memory", keep)

    def end(status: int) -> None:
        calls.append(f"end {status}")
        raise SystemExit(status)

    monkeypatch.setattr(cli, "end_process", end)
    monkeypatch.setattr(sys, "argv", ["harness", "list"])
    with pytest.raises(SystemExit):
        cli.console_main()
    assert calls == ["heap", "end 0"]
    assert capsys.readouterr().out.strip()  # main ran between the two


def test_under_a_profiler_the_command_exits_as_usual_so_the_profile_is_written(
    tmp_path: Path,
) -> None:
    profile = tmp_path / "list.prof"
    done = subprocess.run(
        [sys.executable, "-m", "cProfile", "-o", str(profile), "-m", "harness", "list"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        cwd=ROOT,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip()
    assert profile.stat().st_size > 0


# ---------------------------------------------------------------- what each command imports
HEAVY = {"numpy", "pyrender", "OpenGL", "trimesh", "scipy", "skimage", "OpenImageIO"}


def modules_loaded_by(tmp_path: Path, code: str) -> set[str]:
    """The modules a fresh interpreter holds after running ``code`` (the project importable)."""
    listing = tmp_path / "modules.json"
    dump = f"import json, sys; open({str(listing)!r}, 'w').write(json.dumps([*sys.modules]))"
    script = f"{code}\n{dump}"
    environment = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run([sys.executable, "-c", script], check=True, env=environment, capture_output=True)
    return set(json.loads(listing.read_text()))


def test_importing_the_cli_loads_nothing_heavy(tmp_path: Path) -> None:
    loaded = modules_loaded_by(tmp_path, "import harness.cli")
    assert "harness.cli" in loaded
    assert not {name.partition(".")[0] for name in loaded} & HEAVY


def test_list_loads_no_renderer_and_no_image_library(tmp_path: Path) -> None:
    loaded = modules_loaded_by(tmp_path, "from harness.cli import main; main(['list'])")
    assert "harness.scene.scene" in loaded
    assert not {name.partition(".")[0] for name in loaded} & (HEAVY - {"numpy"})


def write_pair(project: Project, check: str) -> None:
    """A scene ``pair`` of two 64² frames 40° apart, joined by one ``check`` (differ, measure)."""
    project.write_script(
        "pair",
        f"""
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene.scene import Scene, {check}

        SCENE = Scene(
            name="pair",
            size=(64, 64),
            frames=[Pose(name=f"a{{angle}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=angle))
                    for angle in (0, 40)],
            checks=[{check}("a0", "a40")],
        )
        """,
    )


@pytest.mark.slow
def test_check_never_loads_scipy_stats(project: Project, tmp_path: Path) -> None:
    write_pair(project, "differ")
    argv = ["check", *project.args("--out", str(project.out))]
    loaded = modules_loaded_by(tmp_path, f"from harness.cli import main; main({argv!r})")
    checks = json.loads((project.out / "results.json").read_text())["scenes"][0]["checks"]
    (check,) = [c for c in checks if c["expect"] == "differ"]
    assert check["status"] == "pass"
    assert check["metrics"]["psnr"] is not None  # it compared the two
    assert "skimage.metrics._structural_similarity" in loaded
    assert "scipy.stats" not in loaded


def _manifests(snapshot: dict[str, bytes]) -> dict[str, dict[str, Any]]:
    """Each manifest in a :meth:`Project.snapshot`, parsed."""
    return {path: json.loads(data) for path, data in snapshot.items() if path.endswith(".json")}


def _made_here(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    """``update`` of the committed goldens copied into ``project`` changes no byte: they
    hold nothing of the machine that made them, and this renderer's pixels are theirs."""
    committed = project.snapshot()
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0, out
    assert " 0 added, 0 changed," in out
    assert project.snapshot() == committed


@pytest.mark.slow
def test_deleted_goldens_are_recreated_byte_for_byte(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    """Goldens are reproducible: the committed ones pixel for pixel on any machine like
    the project's, and byte for byte on the same machine (deleting and updating)."""
    project.copy_scene("spin")
    _made_here(capsys, project)
    made = project.snapshot()
    for path in (project.golden / "spin").glob("inside_0[34]*"):
        path.unlink()  # inside_030 and inside_045, colour and depth
    (project.golden / "spin" / "outside_090.depth.exr").unlink()
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0, out
    assert "update: 2 added, 1 changed, 45 unchanged, 0 removed" in out
    assert project.snapshot() == made


@pytest.mark.slow
def test_update_of_an_unchanged_tree_changes_no_byte(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    """The committed goldens are the tree: an update of it, on any machine whose renderer
    is theirs, changes no byte (a golden holds nothing of the machine)."""
    for script in sorted((Path(__file__).resolve().parents[2] / "scenes").glob("*.py")):
        project.copy_scene(script.stem)
    _made_here(capsys, project)

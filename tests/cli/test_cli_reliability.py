"""The CLI under hostile input (issue #10): no false pass, nothing lost, one line per error.

Each test reproduces one way a run could lie or lose data, and shows it no longer does.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from harness.cli import main
from tests.conftest import Project

pytestmark = pytest.mark.slow  # child processes, killed and interrupted on purpose


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def results(project: Project) -> dict[str, object]:
    document: dict[str, object] = json.loads((project.out / "results.json").read_text())
    return document


# ------------------------------------------------------- no false pass
@pytest.mark.parametrize("exit_call", ["import sys\nsys.exit(0)\n", "raise SystemExit(3)\n"])
def test_a_script_that_exits_is_an_error_and_the_run_goes_on(
    capsys: pytest.CaptureFixture[str], project: Project, exit_call: str
) -> None:
    project.write_scene("tiny")
    assert main(["update", "tiny", *project.args()]) == 0
    project.write_script("quitter", exit_call)
    capsys.readouterr()
    status, out, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert "ERROR   quitter: " in out
    assert "raised SystemExit" in out
    assert "3 frames: 3 passed" in out
    assert results(project)["exit_code"] == 1
    assert err == ""


def test_check_never_passes_when_fewer_frames_were_judged_than_declared() -> None:
    from harness.results.model import FrameResult, RunResult, SceneResult, Status
    from harness.scene.tolerance import Tolerance

    frame = FrameResult(scene="s", frame="a", status=Status.PASS, tolerance=Tolerance())
    short = SceneResult(scene="s", script="s.py", frames=(frame,), declared=2)
    full = SceneResult(scene="s", script="s.py", frames=(frame,), declared=1)
    assert RunResult(command="check", scenes=(full,), provenance=None).exit_code == 0
    assert RunResult(command="check", scenes=(short,), provenance=None).exit_code == 1
    assert short.failed


def test_a_system_exit_inside_a_command_is_not_a_pass(
    capsys: pytest.CaptureFixture[str], project: Project, monkeypatch: pytest.MonkeyPatch
) -> None:
    project.write_scene("tiny")

    def leave(*args: object, **kwargs: object) -> None:
        raise SystemExit(0)

    monkeypatch.setattr("harness.run.dispatch.run_suite", leave)
    status, _, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 2
    assert "internal error: SystemExit" in err


def test_a_name_clash_writes_and_removes_nothing_of_that_scene(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("spin", angles=list(range(0, 360, 30)))
    project.write_scene("other")
    assert main(["update", *project.args()]) == 0
    before = project.snapshot()
    project.write_scene("spin", angles=[0, 90], file="aaa_copy")
    capsys.readouterr()
    for argv in (["update", "spin"], ["update"]):
        status, out, _ = run(capsys, *argv, *project.args())
        assert status == 1
        assert out.count("is declared by both") == 2
        assert project.snapshot() == before


def test_a_script_that_forces_another_platform_is_only_its_own_error(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", "tiny", *project.args()]) == 0
    project.write_script("forcing", "import os\nos.environ['PYOPENGL_PLATFORM'] = 'egl'\n")
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert "forcing.py: sets PYOPENGL_PLATFORM='egl'" in out
    assert "3 frames: 3 passed" in out
    assert os.environ.get("PYOPENGL_PLATFORM") == "osmesa"


# ----------------------------------------------------- output folders
def test_a_golden_folder_inside_out_is_refused_and_kept(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    golden = project.out / "g"
    assert main(["update", "--scenes", str(project.scenes), "--golden", str(golden)]) == 0
    (project.out / ".harness-output").write_text("")  # even a folder harness made
    before = sorted(golden.rglob("*"))
    capsys.readouterr()
    argv = ["check", "--scenes", str(project.scenes), "--golden", str(golden)]
    status, _, err = run(capsys, *argv, "--out", str(project.out))
    assert status == 2
    assert "holds the golden folder" in err
    assert sorted(golden.rglob("*")) == before


def test_render_out_never_writes_into_golden_or_a_stranger_folder(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    before = project.snapshot()
    mine = project.root / "mine"
    mine.mkdir()
    (mine / "a000.png").write_text("my own file")
    capsys.readouterr()
    base = ["render", "tiny", "--scenes", str(project.scenes), "--golden", str(project.golden)]
    for out in (project.golden / "tiny", project.golden, mine):
        status, _, err = run(capsys, *base, "--out", str(out))
        assert status == 2, err
        assert len(err.strip().splitlines()) == 1
    assert project.snapshot() == before
    assert (mine / "a000.png").read_text() == "my own file"
    fresh = project.root / "fresh"
    assert run(capsys, *base, "--out", str(fresh))[0] == 0
    assert run(capsys, *base, "--out", str(fresh))[0] == 0  # its own folder, again


# ------------------------------------------- a full update's orphans
def test_a_full_update_removes_only_what_valid_manifests_name(
    capsys: pytest.CaptureFixture[str], project: Project, tmp_path_factory: pytest.TempPathFactory
) -> None:
    project.write_scene("tiny")
    project.write_scene("gone")
    assert main(["update", *project.args()]) == 0
    (project.scenes / "gone.py").unlink()
    (project.golden / "gone" / "notes.txt").write_text("mine")
    foreign = project.golden / "foreign"  # someone's folder with a manifest of its own
    foreign.mkdir()
    (foreign / "manifest.json").write_text('{"not": "ours"}')
    (foreign / "data.png").write_text("keep")
    outside = tmp_path_factory.mktemp("outside")
    (outside / "manifest.json").write_text((project.golden / "tiny" / "manifest.json").read_text())
    (outside / "precious.png").write_text("keep")
    (project.golden / "linked").symlink_to(outside)
    capsys.readouterr()
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0, out
    assert sorted(p.name for p in (project.golden / "gone").iterdir()) == ["notes.txt"]
    assert "NOTE    gone: left alone, not named by its manifest: notes.txt" in out
    assert (foreign / "data.png").read_text() == "keep"
    assert "NOTE    foreign: scene script is gone;" in out
    assert "left alone" in out
    assert (outside / "precious.png").read_text() == "keep"
    assert (project.golden / "linked").is_symlink()
    assert "NOTE    linked: scene script is gone;" in out


def test_ctrl_c_during_update_says_truthfully_what_it_left(
    capsys: pytest.CaptureFixture[str], project: Project, monkeypatch: pytest.MonkeyPatch
) -> None:
    from harness.store import journal

    project.write_scene("aaa")
    project.write_scene("bbb")
    assert main(["update", *project.args()]) == 0
    project.write_scene("aaa", angles=[0, 45])
    project.write_scene("bbb", angles=[0, 45])

    def interrupt(step: str) -> None:
        if step == "remove-old" and (project.golden / "aaa" / "a045.png").exists():
            raise KeyboardInterrupt

    monkeypatch.setattr(journal, "on_step", interrupt)
    capsys.readouterr()
    status, _, err = run(capsys, "update", *project.args())
    assert status == 2
    assert err.strip() == (
        "harness update: interrupted; the goldens of aaa are updated (each scene whole); "
        "every other scene's are unchanged"
    )
    monkeypatch.setattr(journal, "on_step", journal._no_fault)
    assert main(["check", *project.args("--out", str(project.out))]) == 1  # bbb is old
    assert main(["update", *project.args()]) == 0
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    assert sorted(p.name for p in project.golden.iterdir()) == ["aaa", "bbb"]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_ctrl_c_between_scenes_names_the_scenes_already_updated(
    capsys: pytest.CaptureFixture[str],
    project: Project,
    monkeypatch: pytest.MonkeyPatch,
    jobs: str,
) -> None:
    """An interrupt while the second scene is under way (rendered in this process, or
    come back from a worker), after the first one's goldens landed: the line names that
    scene, not "goldens are unchanged"."""
    from harness.run import dispatch, runner

    project.write_scene("aaa")
    project.write_scene("bbb")
    assert main(["update", *project.args()]) == 0
    project.write_scene("aaa", angles=[0, 45])
    project.write_scene("bbb", angles=[0, 45])
    landed: list[str] = []

    def interrupting(work: Callable[..., Any]) -> Callable[..., Any]:
        def step(*args: Any, **kwargs: Any) -> Any:
            if landed:  # the other scene is under way: Ctrl-C now
                raise KeyboardInterrupt
            result = work(*args, **kwargs)
            if result is not None and result.written:
                landed.append(result.scene)
            return result

        return step

    if jobs == "1":  # one scene after the other, each committed by runner.update_scene
        monkeypatch.setattr(runner, "update_scene", interrupting(runner.update_scene))
    else:  # workers render; the parent commits a scene when its last unit comes back
        monkeypatch.setattr(dispatch.SceneRun, "take", interrupting(dispatch.SceneRun.take))
    capsys.readouterr()
    status, _, err = run(capsys, "update", "-j", jobs, *project.args())
    assert status == 2
    assert err.strip() == (
        f"harness update: interrupted; the goldens of {landed[0]} are updated (each scene "
        "whole); every other scene's are unchanged"
    )
    other = "bbb" if landed[0] == "aaa" else "aaa"
    assert (project.golden / landed[0] / "a045.png").is_file()
    assert not (project.golden / other / "a045.png").exists()
    assert (project.golden / other / "a040.png").is_file()


def test_a_second_update_refuses_in_one_line_naming_the_holder(
    capsys: pytest.CaptureFixture[str], project: Project, monkeypatch: pytest.MonkeyPatch
) -> None:
    from harness.store import lock

    project.write_scene("tiny")
    project.golden.mkdir()
    monkeypatch.setattr(lock, "DEFAULT_WAIT_S", 0.2)
    with lock.golden_lock(project.golden, command="harness update other"):
        status, _, err = run(capsys, "update", *project.args())
    assert status == 2
    assert len(err.strip().splitlines()) == 1
    assert "held by pid" in err
    assert "(harness update other)" in err
    assert sorted(p.name for p in project.golden.iterdir()) == []


# ------------------------------------------------------ hostile files
def hostile_setup(project: Project) -> None:
    project.write_scene("tiny")
    project.write_scene("other")
    assert main(["update", *project.args()]) == 0


@pytest.mark.parametrize(
    "damage",
    ["fifo", "dev_zero", "bomb", "folder_png", "folder_exr", "folder_manifest", "staged_folder"],
)
def test_a_hostile_golden_file_is_one_error_and_update_repairs_it(
    capsys: pytest.CaptureFixture[str], project: Project, damage: str
) -> None:
    hostile_setup(project)
    folder = project.golden / "tiny"
    png = folder / "a040.png"
    if damage == "fifo":
        png.unlink()
        os.mkfifo(png)
    elif damage == "dev_zero":
        png.unlink()
        png.symlink_to("/dev/zero")
    elif damage == "bomb":
        import OpenImageIO as oiio

        png.unlink()
        spec = oiio.ImageSpec(20000, 20000, 3, oiio.UINT8)
        output = oiio.ImageOutput.create(str(png))
        assert output is not None
        assert output.open(str(png), spec)
        output.write_scanline(0, 0, np.zeros((20000, 3), np.uint8))
        output.close()  # a small file that declares 20000x20000 pixels
    elif damage.startswith("folder_"):
        target = {
            "png": png,
            "exr": folder / "a040.depth.exr",
            "manifest": folder / "manifest.json",
        }
        path = target[damage.removeprefix("folder_")]
        path.unlink()
        path.mkdir()
    elif damage == "staged_folder":
        (folder / ".staged-a040.png").mkdir()
    capsys.readouterr()
    status, out, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert err == ""
    if damage != "staged_folder":
        assert status == 1
        problems = [line for line in out.splitlines() if line.startswith(("ERROR", "NOTE", "FAIL"))]
        assert problems, out
        assert all("tiny" in line for line in problems), out
        assert "harness update tiny" in out
    assert "6 frames" in out
    assert "Traceback" not in out
    assert main(["update", *project.args()]) == 0
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 0, out
    assert not (folder / ".staged-a040.png").exists()


@pytest.mark.parametrize(
    "manifest",
    [
        b"[" * 100_000 + b"]" * 100_000,
        b"\x89PNG\r\n\x1a\n\x00\xff\xfe binary",
        json.dumps({"schema": 1, "scene": "tiny", "tolerance": {}, "provenance": [],
                    "frames": {}}).encode(),
        json.dumps({"schema": 1, "scene": "tiny", "tolerance": {}, "provenance": {},
                    "frames": {"a000": {"color_sha256": 5}}}).encode(),
        json.dumps({"schema": 1, "scene": "tiny", "tolerance": {}, "provenance": {},
                    "frames": {"../x": {}}}).encode(),
    ],
    ids=["depth_bomb", "binary", "provenance_list", "hash_number", "frame_escapes"],
)  # fmt: skip
def test_a_manifest_against_the_schema_is_its_scenes_error_and_update_repairs_it(
    capsys: pytest.CaptureFixture[str], project: Project, manifest: bytes
) -> None:
    hostile_setup(project)
    (project.golden / "tiny" / "manifest.json").write_bytes(manifest)
    capsys.readouterr()
    status, out, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert err == ""
    assert "corrupt manifest" in out
    assert "regenerate with: harness update tiny " in out
    assert "6 frames" in out
    assert main(["update", *project.args()]) == 0
    capsys.readouterr()
    assert run(capsys, "check", *project.args("--out", str(project.out)))[0] == 0


def test_a_golden_folder_that_is_a_file_is_one_line(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    project.golden.write_text("not a folder")
    for command in (["check", "--out", str(project.out)], ["update"]):
        status, _, err = run(capsys, *command[:1], *project.args(*command[1:]))
        assert status == 2
        assert err.strip() == (
            f"harness {command[0]}: --golden {project.golden}: is not a folder; "
            "name a folder for the goldens"
        )


# --------------------------------------------- one bad input, one error
BAD_FRAME_SCENE = """
import numpy as np
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="odd",
    size=(64, 64),
    frames=[
        Pose(name="good", rotation=AxisAngle(axis=(1, 2, 0.5), angle=30), pivot=(0.2, 0, 0.1)),
        Pose(name="none", rotation=None, pivot=(0, 0, 0)),
        Pose(name="huge", rotation=AxisAngle(axis=(1, 0, 0), angle=1e308), pivot=(1e308, 1e308, 0)),
    ],
    agreement_exempt={"none": "no rotation, on purpose", "huge": "overflows, on purpose"},
)
"""


def test_a_bad_frame_is_that_frames_error_only(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", "tiny", *project.args()]) == 0
    project.write_script("odd", BAD_FRAME_SCENE)
    capsys.readouterr()
    status, out, err = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    errors = [line for line in out.splitlines() if line.startswith("ERROR")]
    assert [line.split()[1] for line in errors] == ["odd/none", "odd/huge"], out
    assert "3 passed" in out
    assert "MISSING odd/good" in out
    assert err == ""  # no RuntimeWarning on stderr either


def test_numpy_scalars_as_inputs_are_recorded_as_plain_json(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script(
        "numpy_inputs",
        """
        import numpy as np
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene

        SCENE = Scene(name="numpy_inputs", size=(64, 64), frames=[
            Pose(name="a", rotation=AxisAngle(axis=np.array([1.0, 2.0, 0.5]),
                                              angle=np.float32(30.5)),
                 pivot=(np.float64(0.2), np.int64(0), np.float32(0.1))),
        ])
        """,
    )
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 0, out
    entry = json.loads((project.golden / "numpy_inputs" / "manifest.json").read_text())
    inputs = entry["frames"]["a"]["inputs"]
    assert inputs["axis_angle"]["angle_deg"] == float(np.float32(30.5))
    assert inputs["pivot"] == [0.2, 0, float(np.float32(0.1))]
    assert main(["update", *project.args()]) == 0  # and they compare equal next time
    assert "0 changed, 1 unchanged" in capsys.readouterr().out


def test_an_absurd_size_is_the_scripts_error_with_its_true_cause(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    source = (project.scenes / "tiny.py").read_text().replace("(64, 64)", "(100000, 100000)")
    (project.scenes / "huge.py").write_text(source.replace('"tiny"', '"huge"'))
    assert main(["update", "tiny", *project.args()]) == 0
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 1
    assert "huge.py: scene 'huge': size must be two integers from 16 to 4096" in out
    assert "3 frames: 3 passed" in out


# ------------------------------------------------------------- --verify
def test_verify_decodes_goldens_whose_hashes_were_edited_to_match(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    import hashlib

    from harness.files.image_files import read_png, write_png

    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    png = project.golden / "tiny" / "a040.png"
    write_png(png, 255 - read_png(png))  # repainted ...
    manifest_path = project.golden / "tiny" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    manifest["frames"]["a040"]["png_sha256"] = hashlib.sha256(png.read_bytes()).hexdigest()
    manifest_path.write_text(json.dumps(manifest))  # ... and the manifest edited to match
    capsys.readouterr()
    assert run(capsys, "check", *project.args("--out", str(project.out)))[0] == 0
    status, out, _ = run(capsys, "check", "--verify", *project.args("--out", str(project.out)))
    assert status == 1
    assert "FAIL    tiny/a040" in out


# ------------------------------------------------- one line per error
def test_every_error_is_one_line_even_from_libpng_and_odd_names(
    capfd: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    png = project.golden / "tiny" / "a040.png"
    data = png.read_bytes()
    start = data.index(b"IDAT")
    png.write_bytes(data[: start + 20] + bytes(50) + data[start + 70 :])  # libpng complains
    project.write_script("evil\nname\x1b[2J", "raise ValueError('two\\nlines\\x1b[31m')\n")
    capfd.readouterr()
    status = main(["check", "--quiet", *project.args("--out", str(project.out))])
    out, err = capfd.readouterr()
    assert status == 1
    assert err == ""  # nothing from libpng on the terminal
    lines = out.splitlines()
    headlines = [line for line in lines if not line.startswith(" ")]
    assert len(headlines) == 5, out  # two errors, the summary, the results and report paths
    assert "\x1b" not in out
    start = lines.index("ERROR   tiny/a040")  # the frame's headline, then its details
    png_line = lines[start + 1]
    assert "corrupt or truncated: PNG read error" in png_line
    assert any("evil\\nname\\x1b[2J" in line and "two | lines\\x1b[31m" in line for line in lines)


def test_a_script_importing_opengl_in_a_fresh_process_gets_the_harness_platform(
    project: Project,
) -> None:
    import subprocess
    import sys

    from tests.conftest import ROOT

    project.write_scene("tiny")
    assert main(["update", "tiny", *project.args()]) == 0
    source = (project.scenes / "tiny.py").read_text()
    (project.scenes / "tiny.py").write_text("import OpenGL.GL\n" + source)
    env = {k: v for k, v in os.environ.items() if k not in ("PYOPENGL_PLATFORM", "HARNESS_BACKEND")}
    checked = subprocess.run(
        [sys.executable, "-m", "harness", "check", *project.args("--out", str(project.out))],
        env={**env, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "3 frames: 3 passed" in checked.stdout


def test_a_folder_of_someone_elses_inside_a_scene_stops_only_that_scene(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    project.write_scene("other")
    assert main(["update", *project.args()]) == 0
    stranger = project.golden / "tiny" / "drafts"
    stranger.mkdir()
    (stranger / "idea.txt").write_text("mine")
    project.write_scene("tiny", angles=[0, 45])
    project.write_scene("other", angles=[0, 45])
    before = project.snapshot()
    capsys.readouterr()
    status, out, err = run(capsys, "update", *project.args())
    assert status == 1
    assert err == ""
    assert f"ERROR   tiny: goldens not written: {stranger}: is not a file" in out
    assert "updated other: 1 added" in out
    assert {k: v for k, v in project.snapshot().items() if k.startswith("tiny/")} == {
        k: v for k, v in before.items() if k.startswith("tiny/")
    }
    stranger.rename(project.root / "drafts")
    assert main(["update", *project.args()]) == 0

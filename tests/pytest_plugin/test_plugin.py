"""harness.pytest_plugin.plugin, run by a real pytest in a scratch project.

The inner pytest runs in a separate (spawned) process: its renderer must
not share this one, and a fork of a process with an llvmpipe context hangs.
"""

from __future__ import annotations

import json
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from harness.cli import main
from harness.pytest_plugin.plugin import _program, update_lines
from tests.conftest import TINY_SCENE, comparable

pytestmark = pytest.mark.slow  # each test runs pytest again in a child process

TEST_FILE = """
def test_golden(harness_frame):
    harness_frame.assert_ok()
"""


@pytest.fixture
def scratch(tmp_path: Path) -> Path:
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "tiny.py").write_text(TINY_SCENE.format(name="tiny", angles=[0, 40]))
    (tmp_path / "test_goldens.py").write_text(TEST_FILE)
    (tmp_path / "pytest.ini").write_text("[pytest]\n")
    return tmp_path


def inner_pytest(root: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """pytest in ``root``, without hypothesis's plugin: this venv has it for the suite's own
    tests, the projects these runs stand for do not use it, and it costs each process
    (the run and its xdist workers) a third of a second of import."""
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-v", "-p", "no:cacheprovider",
         "-p", "no:hypothesispytest", *args],
        cwd=root, capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip


def test_every_frame_is_a_test_that_passes_against_its_golden(scratch: Path) -> None:
    assert (
        main(["update", "--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")])
        == 0
    )
    result = inner_pytest(scratch)
    assert result.returncode == 0, result.stdout
    assert "test_golden[tiny/a000] PASSED" in result.stdout
    assert "test_golden[tiny/a040] PASSED" in result.stdout


PROGRAM = _program()  # the inner pytest runs with this interpreter and this PATH


def pasted(hint: str) -> int:
    """``hint`` run as pasted: its program is the one this environment types (checked
    here), its words go to ``harness.cli.main``."""
    words = shlex.split(hint)
    program = shlex.split(PROGRAM)
    assert words[: len(program)] == program, hint
    return main(words[len(program) :])


def hint_after(text: str, marker: str) -> str:
    return text.split(marker)[1].splitlines()[0]


def test_hints_name_the_harness_as_this_environment_runs_it() -> None:
    """``harness`` only where it is this interpreter's console script (not so in the test
    run, whose venv is not on PATH), else this interpreter's ``-m harness``."""
    words = shlex.split(PROGRAM)
    result = subprocess.run(
        [*words, "--help"], capture_output=True, text=True, check=False, timeout=120
    )
    assert result.returncode == 0, result.stderr
    if words != ["harness"]:
        assert words[1:] == ["-m", "harness"]
        assert Path(shutil.which(words[0]) or words[0]).samefile(sys.executable)


def test_a_missing_golden_fails_with_the_commands_that_create_and_accept_it(
    scratch: Path,
) -> None:
    result = inner_pytest(scratch)
    assert result.returncode == 1
    assert "2 failed" in result.stdout
    assert "MISSING tiny/a000\n        no golden " in result.stdout  # headline, then details
    hint = hint_after(result.stdout, "create it with: ")
    assert hint.startswith(f"{PROGRAM} update tiny/a000 --scenes ")
    assert pasted(hint) == 0  # pasted, it works from anywhere
    assert (scratch / "golden" / "tiny" / "a000.png").is_file()
    # no --harness-out: the results are in a temporary folder, named, and accept reads them
    (results,) = [line for line in result.stdout.splitlines() if line.startswith("results: ")]
    out = Path(results.split(" ", 1)[1]).parent
    assert json.loads((out / "results.json").read_text())["summary"]["frames"]["missing"] == 2
    hint = hint_after(result.stdout.split("MISSING tiny/a040")[1], "accept with: ")
    assert hint.startswith(f"{PROGRAM} accept --from {out} tiny/a040 ")
    pasted_in_a_shell = subprocess.run(
        hint, shell=True, cwd="/", capture_output=True, text=True, check=False, timeout=300
    )
    assert pasted_in_a_shell.returncode == 0, pasted_in_a_shell.stdout + pasted_in_a_shell.stderr
    assert inner_pytest(scratch).returncode == 0


def test_a_corrupt_manifest_fails_every_frame_of_its_scene_as_check_does(scratch: Path) -> None:
    argv = ["--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")]
    assert main(["update", *argv]) == 0
    (scratch / "golden" / "tiny" / "manifest.json").write_bytes(b"\xff\xfe not a manifest")
    result = inner_pytest(scratch)
    assert result.returncode == 1
    assert "2 failed" in result.stdout
    assert "corrupt manifest (not UTF-8 text" in result.stdout


def test_options_point_at_other_folders(scratch: Path) -> None:
    (scratch / "scenes").rename(scratch / "elsewhere")
    assert (
        main(["update", "--scenes", str(scratch / "elsewhere"), "--golden", str(scratch / "gold")])
        == 0
    )
    result = inner_pytest(scratch, "--harness-scenes", "elsewhere", "--harness-golden", "gold")
    assert result.returncode == 0, result.stdout
    assert "2 passed" in result.stdout


def test_importing_harness_never_imports_pytest_or_opengl() -> None:
    code = (
        "import sys, harness, harness.geometry.quaternion, harness.geometry.matrices, "
        "harness.run.runner, harness.cli; "
        "bad = [m for m in ('pytest', 'OpenGL', 'pyrender') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stdout


def test_loading_the_plugin_imports_neither_numpy_nor_the_harness_runner() -> None:
    """An xdist controller loads the plugin but collects and runs nothing: it starts its
    workers without paying for numpy or the harness's modules (about 0.25 s)."""
    code = (
        # what configure imports:
        "import sys, harness.pytest_plugin.plugin, harness.files.out_folder; "
        "bad = [m for m in ('numpy', 'harness.run.dispatch', 'harness.results.report') "
        "if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stdout


LINKED = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, agree, measure

SCENE = Scene(
    name="linked",
    size=(48, 48),
    frames=[Pose(name=f"f{i}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=20 * i))
            for i in range(4)],
    checks=[agree("f0", "f0:matrix"), measure("f1", "f3"), agree("f2", "f2:euler")],
)
"""


def test_update_writes_the_selected_frames_and_keeps_the_others(scratch: Path) -> None:
    result = inner_pytest(scratch, "--harness-update", "-k", "a000")
    assert result.returncode == 0, result.stdout
    assert "\nADDED   tiny/a000\n" in result.stdout
    assert "ADDED   tiny/a040" not in result.stdout
    assert sorted(p.name for p in (scratch / "golden" / "tiny").iterdir()) == [
        "a000.depth.exr", "a000.png", "manifest.json",
    ]  # fmt: skip
    result = inner_pytest(scratch, "-o", "harness_update=true")  # the ini key
    assert result.returncode == 0, result.stdout
    assert "\nADDED   tiny/a040\n" in result.stdout
    assert "ADDED   tiny/a000" not in result.stdout  # rendered as its golden: unchanged
    first = (scratch / "golden" / "tiny" / "a000.png").read_bytes()
    (scratch / "scenes" / "tiny.py").write_text(TINY_SCENE.format(name="tiny", angles=[0, 41]))
    result = inner_pytest(scratch, "--harness-update", "-k", "a041")
    assert result.returncode == 0, result.stdout
    golden = sorted(p.name for p in (scratch / "golden" / "tiny").iterdir())
    assert "a000.png" in golden
    assert "a041.png" in golden
    assert "a040.png" in golden  # as `harness update tiny/a041`: only a full update removes
    assert (scratch / "golden" / "tiny" / "a000.png").read_bytes() == first
    assert inner_pytest(scratch).returncode == 0
    result = inner_pytest(scratch, "--harness-update")
    assert result.returncode == 0
    assert "\nREMOVED tiny/a040\n" in result.stdout
    assert not (scratch / "golden" / "tiny" / "a040.png").exists()
    result = inner_pytest(scratch, "--harness-update")
    assert "no golden added, changed or removed" in result.stdout


def test_the_update_summary_says_what_changed_against_the_old_golden() -> None:
    frame = {"scene": "s", "frame": "f", "update": "changed", "metrics": None}
    document = {
        "command": "update",
        "scenes": [
            {"scene": "s", "updated": {"added": 1}, "removed": ["gone"], "frames": [frame]},
            {"scene": "t", "updated": None, "removed": [], "frames": []},
        ],
    }
    assert update_lines(document) == [
        "CHANGED s/f  the old golden could not be read", "REMOVED s/gone", "NOT WRITTEN t",
    ]  # fmt: skip


def test_update_writes_nothing_of_a_scene_whose_check_fails(scratch: Path) -> None:
    (scratch / "scenes" / "linked.py").write_text(
        LINKED.replace('agree("f2", "f2:euler")', 'agree("f2", "f3")')
    )
    result = inner_pytest(scratch, "--harness-update")
    assert result.returncode == 1
    assert "goldens not written" in result.stdout
    assert "\nNOT WRITTEN linked\n" in result.stdout
    assert "\nADDED   tiny/a000\n" in result.stdout
    assert not (scratch / "golden" / "linked").exists()
    assert (scratch / "golden" / "tiny" / "manifest.json").is_file()


def test_out_gets_results_and_evidence_and_junit_gets_metrics_and_attachments(
    scratch: Path,
) -> None:
    result = inner_pytest(
        scratch, "--harness-out", "hout", "--junitxml", "junit.xml",
        "-o", "junit_logging=system-out",
    )  # fmt: skip
    assert result.returncode == 1
    results = json.loads((scratch / "hout" / "results.json").read_text())
    assert results["summary"]["frames"]["missing"] == 2
    assert (scratch / "hout" / "tiny" / "a040.actual.png").is_file()
    junit = (scratch / "junit.xml").read_text()
    assert 'name="harness_status" value="missing"' in junit
    assert f"[[ATTACHMENT|{scratch / 'hout' / 'tiny' / 'a040.actual.png'}]]" in junit
    assert (
        main(["update", "--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")])
        == 0
    )
    inner_pytest(scratch, "--harness-out", "hout", "--junitxml", "junit.xml")
    junit = (scratch / "junit.xml").read_text()
    assert 'name="harness_status" value="pass"' in junit


def test_xdist_workers_render_each_unit_once_and_their_results_merge(scratch: Path) -> None:
    (scratch / "scenes" / "linked.py").write_text(LINKED)
    main(["update", "--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")])
    serial = inner_pytest(scratch, "--harness-out", "serial")
    parallel = inner_pytest(scratch, "-n", "2", "--harness-out", "parallel")
    assert serial.returncode == parallel.returncode == 0, parallel.stdout
    assert "6 passed" in parallel.stdout
    assert "PASSED test_goldens.py::test_golden[linked/f3] " in parallel.stdout  # no unit
    assert "@" not in parallel.stdout.split("FAILURES")[0]
    one = json.loads((scratch / "serial" / "results.json").read_text())
    two = json.loads((scratch / "parallel" / "results.json").read_text())
    assert two.pop("shards")
    for document, out in ((one, "serial"), (two, "parallel")):
        document["work"]["out"] = ""
        document["scenes"] = json.loads(
            json.dumps(document["scenes"]).replace(str(scratch / out), "")
        )
    assert comparable(two) == comparable(one)
    assert not (scratch / "parallel" / ".workers").exists()


def test_an_update_under_xdist_writes_every_scene_once_and_its_results_merge(
    scratch: Path,
) -> None:
    (scratch / "scenes" / "linked.py").write_text(LINKED)
    parallel = inner_pytest(scratch, "-n", "2", "--harness-update", "--harness-out", "hout")
    assert parallel.returncode == 0, parallel.stdout
    assert "6 passed" in parallel.stdout
    merged = json.loads((scratch / "hout" / "results.json").read_text())
    assert not (scratch / "hout" / ".workers").exists()
    assert (scratch / "hout" / "index.html").is_file()
    assert merged["command"] == "update"
    assert [s["scene"] for s in merged["scenes"]] == ["linked", "tiny"]
    assert [[f["frame"] for f in s["frames"]] for s in merged["scenes"]] == [
        ["f0", "f1", "f2", "f3"], ["a000", "a040"],
    ]  # fmt: skip
    assert {f["update"] for s in merged["scenes"] for f in s["frames"]} == {"added"}
    assert len(merged["shards"]) == 2
    golden = ["--golden", str(scratch / "golden")]
    serial = scratch / "serial"
    assert main(["check", "--scenes", str(scratch / "scenes"), *golden, "--out", str(serial)]) == 0
    assert (
        merged["work"]["goldens_sha256"]  # the goldens as they are once both workers wrote
        == json.loads((serial / "results.json").read_text())["work"]["goldens_sha256"]
    )


def test_under_xdist_the_paths_a_failure_prints_are_where_the_evidence_is_merged(
    scratch: Path,
) -> None:
    result = inner_pytest(scratch, "-n", "2", "--harness-out", "hout", "-rA")
    assert result.returncode == 1
    assert "2 failed" in result.stdout
    assert ".workers" not in result.stdout
    attachments = [
        Path(line.split("|", 1)[1].rstrip("]"))
        for line in result.stdout.splitlines()
        if line.startswith("[[ATTACHMENT|")
    ]
    assert len(attachments) == 4  # two missing frames: each keeps its render and its depth
    assert all(path.is_file() for path in attachments)
    hint = result.stdout.split("accept with: ")[1].splitlines()[0].split("  ")[0]
    assert f"--from {scratch / 'hout'} " in hint
    assert pasted(hint) == 0  # pasted, it accepts from the merged folder


def test_under_xdist_without_out_the_paths_printed_are_where_the_evidence_is_merged(
    scratch: Path,
) -> None:
    result = inner_pytest(scratch, "-n", "2", "-rA")
    assert result.returncode == 1
    assert ".workers" not in result.stdout
    harness_lines = [
        line for line in result.stdout.splitlines()
        if line.startswith(("[[ATTACHMENT|", "results: ", "report: ", "MISSING", " "))
    ]  # fmt: skip
    own = [line for line in harness_lines if "popen-gw" in line.replace(str(scratch), "")]
    assert not own  # a path into a worker's own folder
    (results,) = [line for line in result.stdout.splitlines() if line.startswith("results: ")]
    out = Path(results.split(" ", 1)[1]).parent
    assert json.loads((out / "results.json").read_text())["summary"]["frames"]["missing"] == 2
    attachments = [
        Path(line.split("|", 1)[1].rstrip("]"))
        for line in result.stdout.splitlines()
        if line.startswith("[[ATTACHMENT|")
    ]
    assert len(attachments) == 4
    assert all(path.is_file() and path.is_relative_to(out) for path in attachments)
    failures = result.stdout.split("short test summary info")[0]  # under CI, -rA repeats them
    hints = [line.split("accept with: ")[1] for line in failures.splitlines()
             if "accept with: " in line]  # fmt: skip
    assert len(hints) == 2
    assert all(f"--from {out} " in hint for hint in hints)
    assert [pasted(hint) for hint in hints] == [0, 0]
    assert inner_pytest(scratch, "-n", "2").returncode == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--harness-backend", "vulkan"], "ERROR: harness_backend 'vulkan': expected one of"),
        (["--harness-scenes", "nowhere"], "ERROR: harness_scenes: "),
        (["--harness-timeout", "soon"], "ERROR: harness_timeout 'soon'"),
    ],
)
def test_a_bad_option_is_one_usage_error_line(scratch: Path, args: list[str], message: str) -> None:
    result = inner_pytest(scratch, *args)
    assert result.returncode == 4, result.stdout
    assert message in result.stderr
    assert "Traceback" not in result.stdout + result.stderr


TURNED = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="turned",
    size=(96, 96),
    frames=[Pose(name="f", rotation=AxisAngle(axis=(1, 2, 0.5), angle={angle}),
                 pivot=(0.2, 0.0, 0.1))],
)
"""


def test_a_failure_is_told_as_the_turn_between_the_golden_and_the_render(scratch: Path) -> None:
    (scratch / "scenes" / "turned.py").write_text(TURNED.format(angle=40))
    argv = ["--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")]
    assert main(["update", *argv]) == 0
    (scratch / "scenes" / "turned.py").write_text(TURNED.format(angle=40.5))
    result = inner_pytest(scratch, "-k", "turned")
    assert result.returncode == 1
    lines = result.stdout.splitlines()
    (headline,) = [i for i, line in enumerate(lines) if line.startswith("FAIL    turned/f")]
    assert lines[headline] == "FAIL    turned/f"
    line = lines[headline + 2]  # after the pixels that differ: why they do
    assert line.startswith("        inputs changed: ")
    assert (
        "inputs changed: axis_angle.angle_deg 40 → 40.5; the render shows the cube turned "
        "0.50° about (0.44, 0.87, 0.22) and its centre moved by (" in line
    )
    assert " along an edge) from the golden's pose; moved: cube" in line  # 96²: two faces

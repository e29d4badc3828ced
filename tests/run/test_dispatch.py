"""harness.run.dispatch through ``harness check/update -j N``: the same results as in one process.

Workers are spawned processes; each test that uses them pays for their start.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from harness.cli import main
from tests.conftest import Project, comparable

LINKED = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, agree, differ, measure

SCENE = Scene(
    name="linked",
    size=(48, 48),
    frames=[
        Pose(name=f"f{{i}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=20 * i),
             pivot=(0.2, 0.0, {shift} if i == 3 else 0.0))
        for i in range(6)
    ],
    checks=[agree("f0", "f0:matrix"), measure("f4", "f1"), differ("f1", "f2"),
            agree("f3:euler", "f3"), agree("f5", "f5:axis_angle"), measure("f2", "f4:matrix")],
)
"""

CRASHING = """
import os, signal
from dataclasses import dataclass
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

@dataclass(frozen=True, kw_only=True)
class Crash(Pose):
    def transforms(self):
        os.kill(os.getpid(), signal.SIGSEGV)

SCENE = Scene(
    name="crashing",
    size=(32, 32),
    frames=[Pose(name="before", rotation=AxisAngle(axis=(0, 0, 1), angle=5)),
            Crash(name="boom", rotation=AxisAngle(axis=(0, 0, 1), angle=5)),
            Pose(name="after", rotation=AxisAngle(axis=(0, 0, 1), angle=9))],
)
"""

KILLING_THE_RENDERER = """
import os, signal
from dataclasses import dataclass
from harness.frames import Pose
from harness.render.render_process import render_process
from harness.rotations import AxisAngle
from harness.scene import Scene

@dataclass(frozen=True, kw_only=True)
class Kill(Pose):
    def transforms(self):
        os.kill(render_process("osmesa")._child.process.pid, signal.SIGKILL)
        return super().transforms()

SCENE = Scene(
    name="killing",
    size=(32, 32),
    frames=[Pose(name="before", rotation=AxisAngle(axis=(0, 0, 1), angle=5)),
            Kill(name="boom", rotation=AxisAngle(axis=(0, 0, 1), angle=5)),
            Pose(name="after", rotation=AxisAngle(axis=(0, 0, 1), angle=9))],
)
"""

HANGING = """
import time
from dataclasses import dataclass
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

@dataclass(frozen=True, kw_only=True)
class Slow(Pose):
    def transforms(self):
        time.sleep(60)
        return super().transforms()

SCENE = Scene(
    name="hanging",
    size=(32, 32),
    frames=[Pose(name="fine", rotation=AxisAngle(axis=(0, 0, 1), angle=5)),
            Slow(name="stuck", rotation=AxisAngle(axis=(0, 0, 1), angle=5))],
)
"""


def check(project: Project, out: str, *extra: str) -> tuple[int, dict[str, Any], str]:
    status = main(["check", *project.args("--out", str(project.root / out), *extra)])
    text = (project.root / out / "results.json").read_text()
    return status, json.loads(text.replace(str(project.root / out), "OUT")), text


def test_results_with_workers_are_those_of_one_process(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    project.write_script("linked", LINKED.format(shift=0.0))
    project.write_scene("tiny", [0, 30, 60, 90])
    assert main(["update", *project.args()]) == 0
    project.write_script("linked", LINKED.format(shift=0.3))  # f3 now fails against its golden
    project.write_scene("tiny", [0, 30, 61, 90, 120])  # a061 and a120 are missing
    serial_status, serial, _ = check(project, "serial")
    parallel_status, parallel, _ = check(project, "parallel", "-j", "2")
    assert serial_status == parallel_status == 1
    assert comparable(parallel) == comparable(serial)
    frames = {f["frame"]: f["status"] for s in serial["scenes"] for f in s["frames"]}
    assert (frames["f3"], frames["a061"], frames["a120"], frames["a030"]) == (
        "fail", "missing", "missing", "pass",
    )  # fmt: skip
    evidence = sorted(p.name for p in (project.root / "parallel" / "linked").iterdir())
    assert evidence == sorted(p.name for p in (project.root / "serial" / "linked").iterdir())
    assert "f3.diff.png" in evidence


def test_update_with_workers_writes_the_same_goldens_and_only_whole_scenes(
    project: Project, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    project.write_script("linked", LINKED.format(shift=0.0))
    project.write_scene("tiny", [0, 30])
    assert main(["update", *project.args()]) == 0
    serial = project.snapshot()
    for path in project.golden.rglob("*"):
        if path.is_file():
            path.unlink()
    assert main(["update", *project.args("-j", "2")]) == 0
    assert project.snapshot().keys() == serial.keys()
    out = capsys.readouterr().out
    assert "update: 8 added, 0 changed, 0 unchanged, 0 removed" in out
    # a scene whose check now fails is not written at all; the other one is
    project.write_script(
        "linked", LINKED.format(shift=0.0).replace('differ("f1", "f2")', 'differ("f1", "f1")')
    )
    project.write_scene("tiny", [0, 31])
    before = project.snapshot()
    assert main(["update", *project.args("-j", "2")]) == 1
    after = project.snapshot()
    assert {k for k in after if after[k] != before.get(k)} == {
        "tiny/a031.png", "tiny/a031.depth.exr", "tiny/manifest.json",
    }  # fmt: skip
    assert not [p for p in project.golden.rglob(".staged-*")]


def test_a_worker_that_dies_makes_only_its_unit_errors(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    project.write_script("crashing", CRASHING)
    project.write_scene("tiny", [0, 30])
    status, results, _ = check(project, "out", "-j", "2")
    assert status == 1
    scenes = {s["scene"]: s for s in results["scenes"]}
    crashing = {f["frame"]: f for f in scenes["crashing"]["frames"]}
    assert crashing["boom"]["status"] == "error"
    assert "worker process died while rendering frames boom" in crashing["boom"]["message"]
    assert crashing["before"]["status"] == crashing["after"]["status"] == "missing"
    assert [f["status"] for f in scenes["tiny"]["frames"]] == ["missing", "missing"]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_render_process_that_dies_makes_only_its_scene_errors(
    project: Project, capsys: pytest.CaptureFixture[str], jobs: str
) -> None:
    """Every judging process (this one, or each worker) renders in a render process of its
    own: its death is the scene's error, and the next scene renders in a new one."""
    project.write_script("killing", KILLING_THE_RENDERER)
    project.write_scene("tiny", [0, 30])
    status, results, _ = check(project, "out", "-j", jobs)
    assert status == 1
    scenes = {s["scene"]: s for s in results["scenes"]}
    assert "the osmesa render process was killed by SIGKILL" in scenes["killing"]["error"]
    frames = {f["frame"]: f["status"] for f in scenes["killing"]["frames"]}
    assert frames["boom"] == "error"
    if jobs == "2":  # boom is a unit of its own: the other frames were judged
        assert frames["before"] == frames["after"] == "missing"
    else:
        assert set(frames.values()) == {"error"}
    assert [f["status"] for f in scenes["tiny"]["frames"]] == ["missing", "missing"]
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_render_that_hangs_is_its_scenes_error_after_the_timeout(
    project: Project, capsys: pytest.CaptureFixture[str], jobs: str
) -> None:
    project.write_script("hanging", HANGING)
    status, results, _ = check(project, "out", "-j", jobs, "--timeout", "3")
    assert status == 1
    scene = results["scenes"][0]
    assert "timed out after 3 s (--timeout)" in scene["error"]
    assert scene["status"] == "error"
    statuses = {f["frame"]: f["status"] for f in scene["frames"]}
    assert statuses["stuck"] == "error"
    if jobs == "2":  # its own unit: the other frame was judged
        assert statuses["fine"] == "missing"


def test_a_script_that_never_finishes_loading_is_its_error(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    project.write_script("endless", "while True:\n    pass\n")
    project.write_scene("tiny", [0])
    status, results, _ = check(project, "out", "--timeout", "0.5")
    assert status == 1
    scenes = {s["scene"]: s for s in results["scenes"]}
    assert "endless.py: timed out after 0.5 s" in scenes["endless"]["error"]
    assert scenes["tiny"]["frames"][0]["status"] == "missing"


@pytest.mark.parametrize("bad", [["-j", "-1"], ["-j", "two"], ["--timeout", "0"]])
def test_bad_parallel_options_are_usage_errors(
    bad: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["check", *bad]) == 2
    assert "expected" in capsys.readouterr().err


def test_update_of_one_frame_with_workers_is_that_of_one_process(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    project.write_script("linked", LINKED.format(shift=0.0))
    assert main(["update", *project.args()]) == 0
    project.write_script("linked", LINKED.format(shift=0.3))  # f3 moved
    before = project.snapshot()
    capsys.readouterr()
    assert main(["update", "linked/f3", *project.args()]) == 0
    serial_out, serial = capsys.readouterr().out, project.snapshot()
    for name, data in before.items():  # back to the goldens before the update
        (project.golden / name).write_bytes(data)
    assert main(["update", "linked/f3", *project.args("-j", "2")]) == 0
    progress = "linked: pass, 1 frames, 3 checks\n"  # the workers' progress line (a scene done)
    assert capsys.readouterr().out == progress + serial_out
    changed = {k for k in serial if serial[k] != before.get(k)}
    assert {k for k in project.snapshot() if project.snapshot()[k] != before.get(k)} == changed
    assert changed == {"linked/f3.png", "linked/f3.depth.exr", "linked/manifest.json"}


def test_update_renders_in_a_render_process_whose_death_writes_nothing_of_its_scene(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    project.write_script("killing", KILLING_THE_RENDERER)
    project.write_scene("tiny", [0, 30])
    assert main(["update", *project.args()]) == 1
    assert "killing: the osmesa render process was killed by SIGKILL" in capsys.readouterr().out
    assert not (project.golden / "killing").exists()
    assert (project.golden / "tiny" / "manifest.json").is_file()

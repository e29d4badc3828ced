"""harness.cli.progress: off a terminal, a flushed line per scene; quiet prints nothing."""

from __future__ import annotations

import io

from harness.cli.progress import Progress, scene_line
from harness.results.model import FrameResult, SceneResult, Status
from harness.scene.tolerance import Tolerance


def scene(*statuses: Status) -> SceneResult:
    frames = tuple(
        FrameResult(scene="s", frame=f"f{i}", status=st, tolerance=Tolerance())
        for i, st in enumerate(statuses)
    )
    return SceneResult(scene="s", script="s.py", frames=frames)


def test_a_line_per_scene_off_a_terminal() -> None:
    stream = io.StringIO()
    with Progress(3, stream=stream) as progress:
        progress.scene(scene(Status.PASS, Status.PASS))
        progress.scene(scene(Status.PASS, Status.MISSING))
    assert stream.getvalue().splitlines() == [
        "s: pass, 2 frames, 0 checks",
        "s: fail, 2 frames (1 not passing), 0 checks",
    ]


def test_quiet_prints_nothing_and_a_broken_script_is_its_error() -> None:
    stream = io.StringIO()
    with Progress(1, quiet=True, stream=stream) as progress:
        progress.scene(scene(Status.PASS))
    assert stream.getvalue() == ""
    broken = SceneResult(scene="b", script="b.py", error="b.py: raised")
    assert scene_line(broken) == "b: error: b.py: raised"

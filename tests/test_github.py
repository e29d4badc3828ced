"""harness.github: the summary and annotations, from hand-made results."""

from __future__ import annotations

from pathlib import Path

from harness.compare import Tolerance
from harness.github import error_annotations, markdown, publish
from harness.results import FrameResult, RunResult, SceneResult, Status


def run_of(script: Path) -> RunResult:
    frame = FrameResult(
        scene="s", frame="f1", status=Status.FAIL, tolerance=Tolerance(), message="50% off | bad\nx"
    )
    good = FrameResult(scene="s", frame="f0", status=Status.PASS, tolerance=Tolerance())
    broken = SceneResult(scene="b", script=str(script.with_name("b.py")), error="b.py:3: no")
    scene = SceneResult(scene="s", script=str(script), frames=(good, frame))
    return RunResult(command="check", scenes=(broken, scene), provenance=None)


def test_annotations_point_at_the_scene_line_and_escape_the_message(tmp_path: Path) -> None:
    script = tmp_path / "s.py"
    script.write_text("import x\n\n# the scene\nSCENE = make()\n")
    lines = error_annotations(run_of(script))
    assert lines == [
        f"::error file={tmp_path / 'b.py'},line=1,title=harness: b::b.py:3: no",
        f"::error file={script},line=4,title=harness: s/f1::FAIL s/f1: 50%25 off | bad%0Ax",
    ]


def test_the_summary_counts_and_lists_failures_with_their_accept_command(tmp_path: Path) -> None:
    text = markdown(run_of(tmp_path / "s.py"), Path("out"))
    assert "| frames | 1 | 1 | 0 | 0 | |" in text
    assert "- **error** `b`: b.py:3: no" in text
    assert "| fail | `s/f1` |  | 50% off \\| bad x | `harness accept --from out s/f1` |" in text


def test_nothing_is_written_outside_github_actions(tmp_path: Path, capsys: object) -> None:
    publish(run_of(tmp_path / "s.py"), Path("out"), environ={})
    publish(run_of(tmp_path / "s.py"), Path("out"), environ={"GITHUB_ACTIONS": "false"})
    assert not list(tmp_path.iterdir())

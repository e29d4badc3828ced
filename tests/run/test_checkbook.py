"""harness.run.checkbook: checks evaluated as soon as their frames render, images let go of after.

Rendered by :class:`tests.fakes.FakeRenderer`: nothing here needs OpenGL.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.frames import Frame, Pose
from harness.render.renderer import render_frames
from harness.results.model import CheckResult, Status
from harness.rotations import AxisAngle
from harness.run.checkbook import CheckBook
from harness.run.evidence import EvidenceFolder
from harness.scene.scene import Check, Expect, Scene, agree, differ, measure
from tests.fakes import FakeRenderer

AXIS = (1.0, 2.0, 0.5)


def turn(name: str, angle: float, axis: tuple[float, float, float] = AXIS) -> Pose:
    return Pose(name=name, rotation=AxisAngle(axis=axis, angle=angle))


def scene(frames: list[Frame], checks: list[Check] | None = None) -> Scene:
    """Frames with ``checks`` alone: the default agreement is exempted where checks are listed,
    so that each test sees only the checks it is about."""
    exempt = {f.name: "only the checks under test" for f in frames} if checks is not None else {}
    return Scene(name="book", size=(32, 32), frames=frames, checks=checks, agreement_exempt=exempt)


def evaluate(
    declared: Scene, evidence: EvidenceFolder | None = None
) -> tuple[list[list[CheckResult]], CheckBook]:
    """The results each frame completes, in render order, and the book afterwards."""
    book = CheckBook(declared, evidence)
    done = [book.add(rendered) for rendered in render_frames(declared, FakeRenderer())]
    if evidence is not None:
        evidence.finish()  # the pictures are written on the byte thread
    return done, book


def test_a_check_is_evaluated_when_the_later_of_its_frames_renders() -> None:
    declared = scene(
        [turn("a", 0), turn("b", 10), turn("c", 20)],
        [agree("c", "a"), measure("a", "a:matrix"), differ("a", "b")],
    )
    done, book = evaluate(declared)
    labels = [[f"{r.first} {r.expect} {r.second}" for r in results] for results in done]
    assert labels == [
        ["a:quaternion measure a:matrix"],
        ["a:quaternion differ b:quaternion"],
        ["c:quaternion agree a:quaternion"],
    ]
    assert book.due == {}


def test_images_are_held_only_while_a_pending_check_needs_them() -> None:
    declared = scene(
        [turn("a", 0), turn("b", 10), turn("c", 20), turn("d", 30)],
        [agree("a", "d"), agree("b", "b:matrix"), agree("c", "c:euler")],
    )
    book = CheckBook(declared, None)
    held = []
    for rendered in render_frames(declared, FakeRenderer()):
        book.add(rendered)
        held.append(sorted(str(ref) for ref in book.images))
    # a waits for d; b's and c's pairs are done within their own frame; nothing else is kept
    assert held == [["a:quaternion"], ["a:quaternion"], ["a:quaternion"], []]
    assert book.transforms == {}


def test_identical_images_agree_without_being_measured() -> None:
    done, _ = evaluate(scene([turn("a", 40)], [agree("a", "a:matrix")]))
    (result,) = done[0]
    assert result.status == Status.PASS
    assert result.identical is True
    assert result.metrics is None
    assert result.rotation_gap_deg == pytest.approx(0.0, abs=1e-9)


def test_images_that_differ_fail_an_agree_and_pass_a_differ() -> None:
    done, _ = evaluate(scene([turn("a", 0), turn("b", 30)], [agree("a", "b"), differ("a", "b")]))
    agreed, differed = done[1]
    assert agreed.status == Status.FAIL
    assert "pixels differ" in agreed.message
    assert agreed.metrics is not None
    assert agreed.metrics.differing_pixels > 0
    assert differed.status == Status.PASS
    assert differed.message == ""
    assert agreed.rotation_gap_deg == pytest.approx(30.0)
    assert differed.rotation_gap_deg == pytest.approx(30.0)


def test_a_differ_between_images_alike_fails() -> None:
    done, _ = evaluate(scene([turn("a", 40)], [differ("a", "a:euler")]))
    (result,) = done[0]
    assert result.status == Status.FAIL
    assert result.message == "render alike, but must differ"
    assert result.identical is True


def test_a_measure_reports_and_judges_nothing() -> None:
    done, _ = evaluate(scene([turn("a", 0), turn("b", 30)], [measure("a", "b")]))
    (result,) = done[1]
    assert result.status == Status.MEASURED
    assert result.expect == Expect.MEASURE
    assert result.metrics is not None
    assert result.message == ""


def test_a_check_on_a_frame_that_did_not_render_is_an_error() -> None:
    broken = turn("z", 30, axis=(0.0, 0.0, 0.0))
    done, book = evaluate(scene([turn("a", 0), broken], [agree("z", "a"), agree("a", "a:matrix")]))
    assert [r.status for r in done[0]] == [Status.PASS]
    (result,) = done[1]
    assert result.status == Status.ERROR
    assert result.message.startswith("not rendered: book/z: axis")
    assert result.rotation_gap_deg is None
    assert book.images == {}


def test_a_failing_check_leaves_evidence_only_when_there_is_a_folder(tmp_path: Path) -> None:
    evidence = EvidenceFolder(tmp_path / "out", golden_root=tmp_path / "golden")
    evidence.reset()
    declared = scene([turn("a", 0), turn("b", 30)], [agree("a", "b"), differ("a", "b")])
    done, _ = evaluate(declared, evidence)
    failed, passed = done[1]
    stem = tmp_path / "out" / "book" / "a.quaternion__vs__b.quaternion"
    assert failed.evidence.actual == Path(f"{stem}.actual.png")
    assert failed.evidence.golden == Path(f"{stem}.expected.png")
    assert failed.evidence.diff == Path(f"{stem}.diff.png")
    assert all(Path(f"{stem}.{kind}.png").is_file() for kind in ("actual", "expected", "diff"))
    assert passed.evidence.diff is None
    assert evaluate(declared)[0][1][0].evidence.diff is None

"""harness.run.units: frames grouped by the checks that connect them, and put back together."""

from __future__ import annotations

from harness.frames import Pose
from harness.results.model import CheckResult, FrameResult, SceneResult, Status
from harness.rotations import AxisAngle
from harness.run.units import reassemble, split_scene, sub_scene
from harness.scene.scene import Check, Expect, ImageRef, Scene, agree, measure
from harness.scene.tolerance import Tolerance


def pose(name: str, angle: float = 10.0) -> Pose:
    return Pose(name=name, rotation=AxisAngle(axis=(0, 0, 1), angle=angle))


def scene(checks: list[Check] | None = None) -> Scene:
    return Scene(
        name="s",
        frames=[pose(n, i) for i, n in enumerate("abcdef")],
        checks=checks,
    )


def test_without_cross_frame_checks_every_frame_is_a_unit() -> None:
    units = split_scene(scene())
    assert [u.frames for u in units] == [(n,) for n in "abcdef"]
    assert {u.renders for u in units} == {4}
    assert [u.key for u in units] == [f"s/{n}" for n in "abcdef"]


def test_checks_join_frames_transitively_and_units_keep_declared_order() -> None:
    units = split_scene(scene([agree("e", "a"), measure("c", "f"), agree("a:matrix", "c")]))
    assert [u.frames for u in units] == [("a", "c", "e", "f"), ("b",), ("d",)]
    assert [u.renders for u in units] == [16, 4, 4]


def test_a_sub_scene_keeps_the_scene_and_only_the_checks_among_its_frames() -> None:
    whole = scene([agree("a", "b"), agree("c", "d"), measure("b", "a:euler")])
    part = sub_scene(whole, ["b", "a"])
    assert [f.name for f in part.frames] == ["a", "b"]
    pairs = [(c.first, c.second) for c in part.checks or ()]
    declared = {("a", "b"), ("c", "d"), ("b", "a:euler")}
    assert [pair for pair in pairs if pair in declared] == [("a", "b"), ("b", "a:euler")]
    defaults = {pair for pair in pairs if pair not in declared}
    assert {first for first, _ in defaults} == {"a", "b"}  # their representations still agree
    assert (part.name, part.size, part.tolerance) == (whole.name, whole.size, whole.tolerance)


def _frame(name: str) -> FrameResult:
    return FrameResult(scene="s", frame=name, status=Status.PASS, tolerance=Tolerance())


def _check(first: str, second: str) -> CheckResult:
    return CheckResult(
        scene="s",
        first=ImageRef(first, "quaternion"),
        second=ImageRef(second, "quaternion"),
        expect=Expect.AGREE,
        status=Status.PASS,
        tolerance=Tolerance(),
    )


def test_reassembly_orders_frames_as_declared_and_checks_as_they_fall_due() -> None:
    whole = scene()
    # unit 1 = a, c, f (checks due at c, then f, then f); unit 2 = b, d, e
    one = SceneResult(
        scene="s",
        script="x.py",
        frames=(_frame("a"), _frame("c"), _frame("f")),
        checks=(_check("a", "c"), _check("f", "a"), _check("c", "f")),
        notes=("made elsewhere",),
    )
    two = SceneResult(
        scene="s",
        script="x.py",
        frames=(_frame("b"), _frame("d"), _frame("e")),
        checks=(_check("b", "b"), _check("e", "d")),
        notes=("made elsewhere",),
    )
    result = reassemble(whole, "x.py", [two, one])
    assert [f.frame for f in result.frames] == list("abcdef")
    assert [c.frames for c in result.checks] == [
        ("b", "b"), ("a", "c"), ("e", "d"), ("f", "a"), ("c", "f"),
    ]  # fmt: skip
    assert result.notes == ("made elsewhere",)
    assert result.error == ""


def test_reassembly_keeps_the_scenes_exemptions() -> None:
    whole = Scene(
        name="s",
        frames=[pose(n, i) for i, n in enumerate("abc")],
        exempt={"a": "leaves the view on purpose"},
        agreement_exempt={"b": "its euler path is a known gimbal case"},
    )
    result = reassemble(whole, "x.py", [SceneResult(scene="s", script="x.py", frames=())])
    assert result.exempt == {"a": "leaves the view on purpose"}
    assert result.agreement_exempt == {"b": "its euler path is a known gimbal case"}
    assert result.to_dict()["agreement_exempt"] == {"b": "its euler path is a known gimbal case"}

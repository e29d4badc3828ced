"""harness.scene.scene: declarations, default checks, and references to images."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from harness.errors import SceneError
from harness.frames import Frame, Interpolated, Pose
from harness.rotations import AxisAngle
from harness.scene.scene import Expect, ImageRef, Scene, agree, differ, measure

TURN = AxisAngle(axis=(0, 1, 0), angle=30)


def pose(name: str) -> Pose:
    return Pose(name=name, rotation=TURN)


def test_default_checks_make_every_representation_agree_with_the_primary() -> None:
    scene = Scene(name="s", frames=[pose("a"), pose("b")])
    labels = [c.label for c in scene.resolved_checks]
    assert labels == [
        f"{frame}:quaternion agree {frame}:{representation}"
        for frame in ("a", "b")
        for representation in ("matrix", "euler", "axis_angle")
    ]


def test_explicit_checks_resolve_frames_and_representations() -> None:
    frames: list[Frame] = [Interpolated(name="t", start=TURN, end=TURN, t=0.5), pose("p")]
    scene = Scene(
        name="s",
        frames=frames,
        checks=[agree("t", "p"), differ("t:nlerp", "p:euler"), measure("t", "t:basis_slerp")],
    )
    first, second, third = scene.resolved_checks
    assert (first.first, first.second) == (ImageRef("t", "slerp"), ImageRef("p", "quaternion"))
    assert second.expect is Expect.DIFFER
    assert second.first == ImageRef("t", "nlerp")
    assert third.expect is Expect.MEASURE


@pytest.mark.parametrize(
    ("declare", "message"),
    [
        (
            lambda: Scene(name="Bad Name", frames=[pose("a")]),
            "scene name 'Bad Name' is not allowed",
        ),
        (lambda: Scene(name="s", frames=[]), "has no frames"),
        (lambda: Scene(name="s", frames=[pose("a"), pose("a")]), "frame 'a' is declared twice"),
        (lambda: Scene(name="s", frames=[pose("../a")]), "frame name '../a' is not allowed"),
        (
            lambda: Scene(name="s", frames=[pose("a")], checks=[agree("a", "b")]),
            "unknown frame 'b'",
        ),
        (
            lambda: Scene(name="s", frames=[pose("a")], checks=[agree("a", "a:slerp")]),
            "has no representation 'slerp'",
        ),
        (lambda: Scene(name="s", frames=[pose("a")], size=(8, 8)), "size must be"),
    ],
)
def test_invalid_scenes_name_what_is_wrong(declare: Callable[[], Scene], message: str) -> None:
    with pytest.raises(SceneError, match=message):
        declare()


def test_agreement_tolerance_defaults_to_the_golden_tolerance() -> None:
    scene = Scene(name="s", frames=[pose("a")])
    assert scene.agreement_tolerance is scene.tolerance


@pytest.mark.parametrize(
    ("exempt", "message"),
    [
        ({"nope": "why"}, "exempt names unknown frame 'nope'"),
        ({"f": " "}, r"exempt\['f'\] needs a reason"),
    ],
)
def test_an_exemption_names_a_frame_and_a_reason(exempt: dict[str, str], message: str) -> None:
    with pytest.raises(SceneError, match=message):
        Scene(
            name="bad",
            frames=[Pose(name="f", rotation=AxisAngle(axis=(0, 0, 1), angle=30))],
            exempt=exempt,
        )


def test_a_scene_with_exemptions_is_still_hashable() -> None:
    frames = [Pose(name="f", rotation=AxisAngle(axis=(0, 0, 1), angle=30))]
    exempt = Scene(name="a", frames=frames, exempt={"f": "why"})
    assert hash(exempt) == hash(Scene(name="a", frames=frames))
    assert exempt != Scene(name="a", frames=frames)

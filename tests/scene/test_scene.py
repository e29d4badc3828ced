"""harness.scene.scene: declarations, default checks, and references to images."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import pytest

from harness.errors import SceneError
from harness.frames import Frame, Interpolated, Pose
from harness.rotations import AxisAngle
from harness.scene.scene import (
    Expect,
    ImageRef,
    Scene,
    agree,
    differ,
    every_representation_agrees,
    measure,
)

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
    first, second, third = scene.resolved_checks[-3:]  # after the default agreements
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


# ------------------------------------------------ the default agreement is always there
def defaults(*frames: str) -> list[str]:
    return [
        f"{frame}:quaternion agree {frame}:{representation}"
        for frame in frames
        for representation in ("matrix", "euler", "axis_angle")
    ]


def test_a_scenes_checks_add_to_the_default_agreement() -> None:
    scene = Scene(name="s", frames=[pose("a"), pose("b")], checks=[differ("a", "b")])
    labels = [c.label for c in scene.resolved_checks]
    assert labels == [*defaults("a", "b"), "a:quaternion differ b:quaternion"]
    assert [c.expect for c in scene.checks or ()] == [c.expect for c in scene.resolved_checks]
    assert (scene.checks or ())[0] == agree("a", "a:matrix")  # in step: the work units zip them


def test_listing_the_defaults_too_changes_nothing() -> None:
    frames = [pose("a"), pose("b")]
    listed = Scene(
        name="s", frames=frames, checks=[*every_representation_agrees(frames), differ("a", "b")]
    )
    assert (
        listed.resolved_checks
        == Scene(name="s", frames=frames, checks=[differ("a", "b")]).resolved_checks
    )


def test_a_check_of_a_default_pair_replaces_that_agreement_only() -> None:
    """As the slerp scene measures nlerp mid-way instead of requiring it to agree."""
    frames: list[Frame] = [Interpolated(name="t", start=TURN, end=TURN, t=0.5)]
    scene = Scene(
        name="s",
        frames=frames,
        checks=[measure("t", "t:nlerp"), differ("t:basis_slerp", "t")],  # either order
    )
    assert [c.label for c in scene.resolved_checks] == [
        "t:slerp agree t:matrix_slerp",
        "t:slerp agree t:matrix_lerp",
        "t:slerp measure t:nlerp",
        "t:basis_slerp differ t:slerp",
    ]


def test_an_agreement_exemption_drops_that_frames_agreement_and_keeps_its_checks() -> None:
    scene = Scene(
        name="s",
        frames=[pose("a"), pose("b")],
        checks=[agree("a", "a:euler"), differ("a", "b")],
        agreement_exempt={"a": "its Euler path is the one under test"},
    )
    assert [c.label for c in scene.resolved_checks] == [
        *defaults("b"),
        "a:quaternion agree a:euler",
        "a:quaternion differ b:quaternion",
    ]
    assert scene.agreement_exempt == {"a": "its Euler path is the one under test"}


@pytest.mark.parametrize(
    ("agreement_exempt", "message"),
    [
        ({"nope": "why"}, "agreement_exempt names unknown frame 'nope'"),
        ({"f": ""}, r"agreement_exempt\['f'\] needs a reason"),
        ({"f": None}, r"agreement_exempt\['f'\] needs a reason, got None"),
        ("why", "agreement_exempt must map frame names to reasons, got str"),
    ],
)
def test_an_agreement_exemption_names_a_frame_and_a_reason(
    agreement_exempt: object, message: str
) -> None:
    with pytest.raises(SceneError, match=message):
        Scene(name="s", frames=[pose("f")], agreement_exempt=agreement_exempt)  # type: ignore[arg-type]


def test_a_part_of_a_scene_keeps_exactly_its_checks_and_its_exemptions() -> None:
    """What ``update SCENE/FRAME`` and the work units make with dataclasses.replace."""
    scene = Scene(
        name="s",
        frames=[pose("a"), pose("b")],
        checks=[differ("a", "b")],
        exempt={"b": "why"},
        agreement_exempt={"b": "why not"},
    )
    own = [c for c in scene.checks or () if c.expect is Expect.DIFFER]
    part = replace(scene, frames=scene.frames, checks=own)  # the partner's agreements left out
    assert [c.label for c in part.resolved_checks] == ["a:quaternion differ b:quaternion"]
    alone = replace(scene, frames=[scene.frame("a")], checks=[])  # b's exemptions stay valid
    assert alone.resolved_checks == ()
    assert alone.exempt == {"b": "why"}
    assert replace(scene).resolved_checks == scene.resolved_checks

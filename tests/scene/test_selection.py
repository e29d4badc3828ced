"""harness.scene.selection: SCENE and SCENE/FRAME words, and the part of a scene a frame needs."""

from __future__ import annotations

import pytest

from harness.errors import UsageError
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, agree, differ
from harness.scene.selection import Selection, needed_part


def test_a_scene_named_alone_selects_all_of_its_frames() -> None:
    selection = Selection.parse(["a/f1", "b", "a/f2", "b/f3"])
    assert selection.scenes == ["a", "b"]
    assert selection.named("a") == frozenset({"f1", "f2"})
    assert selection.named("b") is None
    assert selection.includes("a", "f1")
    assert not selection.includes("a", "f9")
    assert selection.includes("b", "anything")
    assert not selection.includes("c", "f1")
    assert Selection.parse([]).includes("c", "f1")


@pytest.mark.parametrize("word", ["/f", "a/", "a/b/c", ""])
def test_malformed_words_are_usage_errors(word: str) -> None:
    with pytest.raises(UsageError, match="expected SCENE or SCENE/FRAME"):
        Selection.parse([word])


def test_unknown_frames_are_named_with_the_known_ones() -> None:
    with pytest.raises(UsageError, match=r"scene 'a' has no frame 'zz'; its frames: f1, f2"):
        Selection.parse(["a/zz"]).check_frames_exist("a", ["f1", "f2"])


def pose(name: str, angle: float) -> Pose:
    return Pose(name=name, rotation=AxisAngle(axis=(0, 1, 0), angle=angle))


def test_needed_part_keeps_the_frames_their_checks_compare_with() -> None:
    scene = Scene(
        name="s",
        frames=[pose("a", 0), pose("b", 10), pose("c", 20), pose("d", 30)],
        checks=[agree("a", "a:matrix"), differ("b", "c"), agree("c", "d")],
    )
    part = needed_part(scene, frozenset({"b"}))
    assert [f.name for f in part.frames] == ["b", "c"]
    assert [c.label for c in part.resolved_checks] == [  # c's own agreements are not added
        "b:quaternion agree b:matrix",
        "b:quaternion agree b:euler",
        "b:quaternion agree b:axis_angle",
        "b:quaternion differ c:quaternion",
    ]
    assert [f.name for f in needed_part(scene, frozenset({"a"})).frames] == ["a"]


def test_needed_part_of_a_scene_exempting_a_frame_left_out() -> None:
    scene = Scene(
        name="s",
        frames=[pose("a", 0), pose("b", 10)],
        exempt={"b": "clipped on purpose"},
        agreement_exempt={"b": "its paths disagree on purpose"},
    )
    part = needed_part(scene, frozenset({"a"}))
    assert [f.name for f in part.frames] == ["a"]
    assert part.exempt == {"b": "clipped on purpose"}
    assert len(part.resolved_checks) == 3


def test_a_frame_pattern_is_the_frames_it_matches() -> None:
    from harness.scene.selection import Selection

    known = {"tumble": ["aa_x90", "aa_y90", "eul_y90"], "spin": ["a", "b"]}
    chosen = Selection.parse(["tumble/aa*", "spin/b"]).expanded(known)
    assert chosen.named("tumble") == frozenset({"aa_x90", "aa_y90"})
    assert chosen.includes("tumble", "aa_y90")
    assert not chosen.includes("tumble", "eul_y90")
    assert chosen.named("spin") == frozenset({"b"})
    both = Selection.parse(["tumble/[ae]*_y90"]).expanded(known).named("tumble")
    assert both == frozenset({"aa_y90", "eul_y90"})


def test_a_pattern_that_matches_no_frame_is_a_usage_error_listing_them() -> None:
    from harness.errors import UsageError
    from harness.scene.selection import Selection

    with pytest.raises(
        UsageError, match=r"tumble/zz\*: matches no frame of 'tumble'; its frames: aa, bb"
    ):
        Selection.parse(["tumble/zz*"]).expanded({"tumble": ["aa", "bb"]})

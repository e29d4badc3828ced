"""harness.scene.frames: every representation's pose, numerically, before anything is rendered."""

from __future__ import annotations

import numpy as np
import pytest

from harness.frames import Composed, Difference, DoubleCover, Frame, Interpolated, Pose
from harness.rotations import AxisAngle, Euler
from harness.scene.loader import Suite

TURN = AxisAngle(axis=(1, 2, 0.5), angle=70)
OTHER = Euler(x=20, y=-35, z=110)
PIVOT = (0.3, -0.2, 0.4)


def test_suite_poses_that_must_agree_agree_to_1e12(suite: Suite) -> None:
    for loaded in suite.scenes:
        scene = loaded.scene
        poses = {f.name: f.transforms() for f in scene.frames}
        for check in scene.resolved_checks:
            if check.expect != "agree":
                continue
            a = poses[check.first.frame][check.first.representation]
            b = poses[check.second.frame][check.second.representation]
            np.testing.assert_allclose(a, b, atol=1e-12, err_msg=f"{scene.name}: {check.label}")


@pytest.mark.parametrize(
    "frame",
    [
        Pose(name="p", rotation=TURN, pivot=PIVOT),
        DoubleCover(name="d", rotation=TURN, pivot=PIVOT),
        Interpolated(name="i", start=TURN, end=OTHER, t=0.3, pivot=PIVOT),
        Composed(name="c", first=TURN, then=OTHER, pivot=PIVOT),
        Difference(name="f", start=TURN, end=OTHER, pivot=PIVOT),
    ],
)
def test_every_pose_is_rigid_and_fixes_the_pivot(frame: Frame) -> None:
    poses = frame.transforms()
    assert tuple(poses) == frame.representations
    for pose in poses.values():
        rotation = pose[:3, :3]
        np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(pose @ [*PIVOT, 1.0], [*PIVOT, 1.0], atol=1e-12)


def test_composition_is_not_commutative() -> None:
    ab = Composed(name="ab", first=TURN, then=OTHER).transforms()["product"]
    ba = Composed(name="ba", first=OTHER, then=TURN).transforms()["product"]
    assert np.abs(ab - ba).max() > 0.1


def test_difference_reaches_the_end_orientation() -> None:
    poses = Difference(name="f", start=TURN, end=OTHER, pivot=PIVOT).transforms()
    direct = Pose(name="p", rotation=OTHER, pivot=PIVOT).transforms()["matrix"]
    for pose in poses.values():
        np.testing.assert_allclose(pose, direct, atol=1e-12)


def test_lerps_drift_mid_way_and_meet_at_the_ends() -> None:
    for t, expect_drift in ((0.0, False), (0.3, True), (1.0, False)):
        poses = Interpolated(name="i", start=TURN, end=OTHER, t=t).transforms()
        for name in ("matrix_lerp", "basis_slerp"):
            drift = np.abs(poses[name] - poses["slerp"]).max()
            assert (drift > 1e-3) == expect_drift, (t, name, drift)


def test_bad_inputs_raise_when_the_pose_is_built_not_when_declared() -> None:
    frame = Pose(name="z", rotation=AxisAngle(axis=(0, 0, 0), angle=10))  # declaring is fine
    with pytest.raises(ValueError, match="axis"):
        frame.transforms()
    with pytest.raises(ValueError, match="finite"):
        Pose(name="n", rotation=Euler(x=float("nan"), y=0, z=0)).transforms()
    with pytest.raises(ValueError, match="t"):
        Interpolated(name="i", start=TURN, end=OTHER, t=float("inf")).transforms()

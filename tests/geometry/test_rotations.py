"""harness.geometry.rotations: the inputs scenes write, built on each path on its own."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as ScipyRotation

from harness.rotations import AxisAngle, Euler, Rotation

TOL = 1e-12


@pytest.mark.parametrize(
    "rotation",
    [
        AxisAngle(axis=(1.0, 2.0, 0.5), angle=70.0),
        AxisAngle(axis=(0.0, 0.0, 3.0), angle=-180.0),
        Euler(x=20.0, y=-35.0, z=110.0),
        Euler(x=90.0, y=30.0, z=0.0),  # gimbal lock in ZXY
        Euler(x=10.0, y=20.0, z=30.0, order="XYZ"),
    ],
)
def test_the_quaternion_and_the_matrix_path_build_the_same_rotation(rotation: Rotation) -> None:
    np.testing.assert_allclose(rotation.quaternion().to_matrix(), rotation.matrix(), atol=TOL)


def test_axis_angle_is_in_degrees_about_an_axis_of_any_length() -> None:
    expected = ScipyRotation.from_rotvec(np.deg2rad(70.0) * np.array([0.0, 0.6, 0.8])).as_matrix()
    np.testing.assert_allclose(AxisAngle(axis=(0.0, 3.0, 4.0), angle=70.0).matrix(), expected)


def test_euler_defaults_to_unitys_zxy_about_the_fixed_axes() -> None:
    rotation = Euler(x=20.0, y=-35.0, z=110.0)
    assert rotation.order == "ZXY"
    # z first, then x, then y, about the fixed axes: scipy's extrinsic "zxy"
    expected = ScipyRotation.from_euler("zxy", [110.0, 20.0, -35.0], degrees=True).as_matrix()
    np.testing.assert_allclose(rotation.matrix(), expected, atol=TOL)


def test_describe_records_the_inputs_as_written() -> None:
    assert AxisAngle(axis=(1, 2, 0.5), angle=70).describe() == {
        "axis_angle": {"axis": [1, 2, 0.5], "angle_deg": 70}
    }
    assert Euler(x=1, y=2, z=3).describe() == {
        "euler_deg": {"x": 1, "y": 2, "z": 3, "order": "ZXY"}
    }


def test_bad_inputs_raise_when_a_path_builds_them_not_when_declared() -> None:
    zero = AxisAngle(axis=(0.0, 0.0, 0.0), angle=10.0)  # declaring is fine
    with pytest.raises(ValueError, match="axis"):
        zero.quaternion()
    with pytest.raises(ValueError, match="axis"):
        zero.matrix()
    bad_order = Euler(x=0.0, y=0.0, z=0.0, order="XYX")
    with pytest.raises(ValueError, match="order"):
        bad_order.quaternion()
    with pytest.raises(ValueError, match="order"):
        bad_order.matrix()

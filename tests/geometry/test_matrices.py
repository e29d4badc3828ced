"""harness.geometry.matrices against scipy and trimesh, and against the quaternion path."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest
import trimesh.transformations as tt
from hypothesis import assume, given
from hypothesis import strategies as st
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from harness.geometry import matrices, quaternion
from harness.geometry.matrices import (
    axis_angle_from_matrix,
    basis_slerp,
    gram_schmidt,
    matrix_from_axis_angle,
    matrix_from_euler,
    matrix_lerp,
    matrix_slerp,
    rotation_about,
    rotation_angle,
    translation,
)
from harness.geometry.quaternion import Quaternion, nlerp, slerp
from harness.geometry.types import FloatArray
from tests.strategies import angles, axes, degrees, points, random_unit, unit_quaternions

TOL = 1e-12
ORDERS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]


def test_matrix_path_never_imports_the_quaternion_path() -> None:
    code = (
        "import sys, harness.geometry.matrices; "
        "bad = [m for m in sys.modules if m.startswith('harness.geometry.quaternion')]; "
        "sys.exit(1 if bad else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# ------------------------------------------------------------- elementary
@given(axes, angles)
def test_rodrigues_matches_scipy_trimesh_and_quaternion(axis: np.ndarray, angle: float) -> None:
    r = matrix_from_axis_angle(axis, angle)
    unit = axis / np.linalg.norm(axis)
    np.testing.assert_allclose(r, Rotation.from_rotvec(unit * angle).as_matrix(), atol=TOL)
    np.testing.assert_allclose(r, tt.rotation_matrix(angle, axis)[:3, :3], atol=TOL)
    np.testing.assert_allclose(r, Quaternion.from_axis_angle(axis, angle).to_matrix(), atol=TOL)


def test_rodrigues_in_degrees_and_broadcasting() -> None:
    r = matrix_from_axis_angle([0, 0, 1], [0.0, 90.0, 180.0], degrees=True)
    assert r.shape == (3, 3, 3)
    np.testing.assert_allclose(r[1] @ [1, 0, 0], [0, 1, 0], atol=TOL)
    np.testing.assert_allclose(r[2] @ [1, 0, 0], [-1, 0, 0], atol=TOL)


@pytest.mark.parametrize("order", ORDERS)
@given(degrees, degrees, degrees)
def test_euler_matrix_matches_scipy_and_quaternion(
    order: str, x: float, y: float, z: float
) -> None:
    by_axis = {"X": x, "Y": y, "Z": z}
    expected = Rotation.from_euler(order.lower(), [by_axis[a] for a in order], degrees=True)
    r = matrix_from_euler(x, y, z, order)
    np.testing.assert_allclose(r, expected.as_matrix(), atol=TOL)
    np.testing.assert_allclose(r, Quaternion.from_euler(x, y, z, order).to_matrix(), atol=TOL)


def test_euler_matrix_default_is_ry_rx_rz() -> None:
    x, y, z = 10.0, 20.0, 30.0
    expected = (
        matrix_from_axis_angle([0, 1, 0], y, degrees=True)
        @ matrix_from_axis_angle([1, 0, 0], x, degrees=True)
        @ matrix_from_axis_angle([0, 0, 1], z, degrees=True)
    )
    np.testing.assert_allclose(matrix_from_euler(x, y, z), expected, atol=TOL)


def test_euler_matrix_matches_trimesh_static_axes() -> None:
    # trimesh's 'sxyz' is static (extrinsic) x, then y, then z.
    rng = np.random.default_rng(1)
    for x, y, z in rng.uniform(-np.pi, np.pi, size=(50, 3)):
        expected = tt.euler_matrix(x, y, z, "sxyz")[:3, :3]
        np.testing.assert_allclose(
            matrix_from_euler(x, y, z, "XYZ", degrees=False), expected, atol=TOL
        )


# ------------------------------------------------------------------ pivots
def test_translation_moves_points() -> None:
    m = translation([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(m @ [0, 0, 0, 1], [1, 2, 3, 1])
    assert translation(np.zeros((4, 3))).shape == (4, 4, 4)


@given(unit_quaternions(), points)
def test_rotation_about_matches_the_quaternion_path(q: Quaternion, pivot: np.ndarray) -> None:
    m = rotation_about(q.to_matrix(), pivot)
    np.testing.assert_allclose(m, quaternion.rotation_about(q, pivot), atol=1e-11)
    np.testing.assert_allclose(m @ np.append(pivot, 1), np.append(pivot, 1), atol=1e-11)


def test_about_pivot_matches_trimesh_rotation_with_point() -> None:
    rng = np.random.default_rng(2)
    for _ in range(50):
        axis, angle, pivot = rng.normal(size=3), rng.uniform(-np.pi, np.pi), rng.normal(size=3)
        expected = tt.rotation_matrix(angle, axis, point=pivot)
        np.testing.assert_allclose(
            rotation_about(matrix_from_axis_angle(axis, angle), pivot), expected, atol=TOL
        )


# --------------------------------------------------------------------- log
@given(axes, st.floats(0.0, np.pi))
def test_log_inverts_rodrigues(axis: np.ndarray, angle: float) -> None:
    found_axis, found_angle = axis_angle_from_matrix(matrix_from_axis_angle(axis, angle))
    np.testing.assert_allclose(found_angle, angle, atol=1e-12)
    np.testing.assert_allclose(
        matrix_from_axis_angle(found_axis, found_angle),
        matrix_from_axis_angle(axis, angle),
        atol=TOL,
    )


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-6, np.pi / 2, np.pi - 1e-6, np.pi - 1e-12, np.pi])
def test_log_is_accurate_at_zero_and_half_turn(angle: float) -> None:
    axis = np.random.default_rng(3).normal(size=(300, 3))
    r = matrix_from_axis_angle(axis, angle)
    found_axis, found_angle = axis_angle_from_matrix(r)
    np.testing.assert_allclose(found_angle, angle, atol=1e-12)
    np.testing.assert_allclose(matrix_from_axis_angle(found_axis, found_angle), r, atol=TOL)
    expected = Rotation.from_matrix(r).magnitude()
    np.testing.assert_allclose(found_angle, expected, atol=1e-9)


@given(unit_quaternions())
def test_rotation_angle_is_the_logarithms_angle(q: Quaternion) -> None:
    r = q.to_matrix()
    assert rotation_angle(r) == axis_angle_from_matrix(r)[1]  # the same bits


def test_rotation_angle_broadcasts() -> None:
    angles_ = np.linspace(0.0, np.pi, 7)
    r = matrix_from_axis_angle(np.random.default_rng(5).normal(size=(7, 3)), angles_)
    np.testing.assert_array_equal(rotation_angle(r), axis_angle_from_matrix(r)[1])
    np.testing.assert_allclose(rotation_angle(r), angles_, atol=1e-12)


def test_the_angle_of_one_matrix_is_the_same_bits_as_numpy_s_reductions_give() -> None:
    """One matrix goes through a float path (rotation gaps, one per check); it must give
    the bits of the array path, which reduces with numpy."""
    from harness.geometry.matrices import _skew_sine_cosine

    rng = np.random.default_rng(11)
    count = 4000
    turns = matrix_from_axis_angle(rng.normal(size=(count, 3)), rng.uniform(0, np.pi, count))
    tiny = matrix_from_axis_angle(rng.normal(size=(count, 3)), rng.uniform(0, 1e-6, count))
    gaps = turns @ np.swapaxes(turns, -1, -2)  # products a hair from the identity
    for r in (*turns, *tiny, *gaps, np.eye(3), np.diag([1.0, -1.0, -1.0])):
        _, sin, cos = _skew_sine_cosine(r)
        assert rotation_angle(r) == np.arctan2(sin, cos)
        assert rotation_angle(r).shape == ()


def test_log_of_identity_is_zero_about_x() -> None:
    axis, angle = axis_angle_from_matrix(np.eye(3))
    assert angle == 0.0
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])


# ----------------------------------------------------------- interpolation
@given(unit_quaternions(), unit_quaternions(), st.floats(0.0, 1.0))
def test_matrix_slerp_equals_quaternion_slerp(a: Quaternion, b: Quaternion, t: float) -> None:
    # At exactly 180° apart the two shortest arcs (±90° mid-way) are equally right.
    assume(a.angle_to(b) < np.pi - 1e-6)
    expected = slerp(a, b, t).to_matrix()
    np.testing.assert_allclose(matrix_slerp(a.to_matrix(), b.to_matrix(), t), expected, atol=1e-9)


def test_matrix_slerp_equals_quaternion_slerp_tightly_away_from_half_turns() -> None:
    a, b = random_unit(500, seed=4), random_unit(500, seed=5)
    keep = a.angle_to(b) < 3.0
    for t in (0.0, 0.3, 0.5, 1.0):
        got = matrix_slerp(a.to_matrix(), b.to_matrix(), t)[keep]
        np.testing.assert_allclose(got, slerp(a, b, t).to_matrix()[keep], atol=TOL)


def test_gram_schmidt_orthonormalises_in_column_order() -> None:
    m = np.array([[2.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 3.0]])
    q = gram_schmidt(m)
    np.testing.assert_allclose(q.T @ q, np.eye(3), atol=TOL)
    np.testing.assert_allclose(q[:, 0], [1, 0, 0], atol=TOL)  # first column keeps its direction
    np.testing.assert_allclose(
        np.linalg.qr(m)[0] @ np.diag(np.sign(np.diag(np.linalg.qr(m)[1]))), q, atol=TOL
    )


def test_gram_schmidt_refuses_collapsed_basis() -> None:
    with pytest.raises(ValueError, match="linearly dependent"):
        gram_schmidt([[1.0, 2.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("interpolate", [matrix_lerp, basis_slerp])
def test_lerp_variants_are_rotations_and_exact_only_at_endpoints(
    interpolate: Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray],
) -> None:
    a, b = random_unit(200, seed=6), random_unit(200, seed=7)
    keep = a.angle_to(b) < 2.5  # lerp of matrices collapses near 180°
    ra, rb = a.to_matrix()[keep], b.to_matrix()[keep]
    for t in (0.0, 1.0):
        np.testing.assert_allclose(
            interpolate(ra, rb, t), slerp(a, b, t).to_matrix()[keep], atol=TOL
        )
    middle = interpolate(ra, rb, 0.3)
    np.testing.assert_allclose(
        np.swapaxes(middle, -1, -2) @ middle, np.broadcast_to(np.eye(3), middle.shape), atol=TOL
    )
    np.testing.assert_allclose(np.linalg.det(middle), 1.0, atol=TOL)
    drift = np.abs(middle - slerp(a, b, 0.3).to_matrix()[keep]).max(axis=(-2, -1))
    assert np.median(drift) > 1e-3


def test_nlerp_is_not_matrix_lerp() -> None:
    a, b = random_unit(50, seed=8), random_unit(50, seed=9)
    gap = np.abs(nlerp(a, b, 0.3).to_matrix() - matrix_lerp(a.to_matrix(), b.to_matrix(), 0.3))
    assert np.median(gap.max(axis=(-2, -1))) > 1e-3


# --------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: matrix_from_axis_angle([0, 0, 0], 1.0), "axis"),
        (lambda: matrix_from_axis_angle([1, 0, np.nan], 1.0), "axis.*finite"),
        (lambda: matrix_from_axis_angle([1, 0], 1.0), "axis.*shape"),
        (lambda: matrix_from_euler(0, 0, 0, "XXY"), "order"),
        (lambda: matrix_from_euler(np.inf, 0, 0), "x"),
        (lambda: translation([1, 2]), "offset"),
        (lambda: rotation_about(np.diag([1.0, -1.0, 1.0]), [0, 0, 0]), "rotation.*reflection"),
        (lambda: rotation_about(np.eye(3), [0, 0]), "pivot"),
        (lambda: axis_angle_from_matrix(1.01 * np.eye(3)), "rotation.*not a rotation"),
        (lambda: rotation_angle(np.diag([1.0, -1.0, 1.0])), "rotation.*reflection"),
        (lambda: matrix_slerp(np.eye(3), np.ones((3, 3)), 0.5), "r1"),
        (lambda: matrix_lerp(np.eye(3), np.eye(3), np.nan), "t"),
        (lambda: gram_schmidt(np.eye(4)), "matrix"),
    ],
)
def test_bad_input_names_the_argument(call: Callable[[], object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()


def test_public_names() -> None:
    assert set(matrices.__all__) == {
        "rotation_about", "axis_angle_from_matrix", "matrix_from_axis_angle", "basis_slerp",
        "matrix_from_euler", "gram_schmidt", "matrix_lerp", "matrix_slerp", "rotation_angle",
        "translation",
    }  # fmt: skip


def test_the_first_names_of_the_matrix_path_still_work() -> None:
    """Code written against issue #2's names keeps running."""
    assert matrices.axis_angle_matrix is matrices.matrix_from_axis_angle
    assert matrices.euler_matrix is matrices.matrix_from_euler
    assert matrices.about_pivot is matrices.rotation_about

"""geometry.quaternion against scipy's Rotation and trimesh.transformations, and its own algebra."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pytest
import trimesh.transformations as tt
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from harness.geometry.quaternion import Quaternion, difference, nlerp, rotation_about, slerp
from tests.strategies import angles, axes, degrees, points, random_unit, unit_quaternions

TOL = 1e-12
ORDERS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]


def scipy_rotation(q: Quaternion) -> Rotation:
    return Rotation.from_quat(q.wxyz, scalar_first=True)


def assert_same_orientation(a: Quaternion, b: Quaternion, atol: float = TOL) -> None:
    """q and −q are one rotation: compare up to sign."""
    __tracebackhide__ = True
    sign = np.where(a.dot(b) < 0, -1.0, 1.0)[..., None]
    np.testing.assert_allclose(a.wxyz, sign * b.wxyz, atol=atol, rtol=0)


def unity_euler_as_scipy(x: float, y: float, z: float) -> Rotation:
    """Unity's Euler(x, y, z) is scipy's extrinsic 'zxy' with the angles in that order."""
    return Rotation.from_euler("zxy", [z, x, y], degrees=True)


# --------------------------------------------------------------- construction
def test_components_and_array_construction_agree() -> None:
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    assert q == Quaternion([1.0, 2.0, 3.0, 4.0])
    assert [float(c) for c in (q.w, q.x, q.y, q.z)] == [1.0, 2.0, 3.0, 4.0]
    np.testing.assert_array_equal(q.vector, [2.0, 3.0, 4.0])
    assert q.shape == ()


def test_components_broadcast() -> None:
    q = Quaternion(np.ones(5), 0.0, 0.0, 0.0)
    assert q.shape == (5,)
    assert q.wxyz.shape == (5, 4)


def test_identity_has_requested_shape() -> None:
    identity = Quaternion.identity((2, 3))
    assert identity.shape == (2, 3)
    np.testing.assert_array_equal(identity.wxyz[1, 2], [1, 0, 0, 0])


def test_indexing_and_iteration() -> None:
    q = random_unit(4, seed=1)
    assert len(q) == 4
    assert q[2] == Quaternion(q.wxyz[2])
    assert [r == q[i] for i, r in enumerate(q)] == [True] * 4


# ------------------------------------------------------------------- algebra
@pytest.mark.parametrize(
    ("a", "b", "product"),
    [
        ("i", "i", "-1"), ("j", "j", "-1"), ("k", "k", "-1"),
        ("i", "j", "k"), ("j", "k", "i"), ("k", "i", "j"),
        ("j", "i", "-k"), ("k", "j", "-i"), ("i", "k", "-j"),
    ],
)  # fmt: skip
def test_unit_products(a: str, b: str, product: str) -> None:
    basis = {"1": (1, 0, 0, 0), "i": (0, 1, 0, 0), "j": (0, 0, 1, 0), "k": (0, 0, 0, 1)}
    sign = -1.0 if product.startswith("-") else 1.0
    expected = Quaternion(sign * np.array(basis[product.lstrip("-")], dtype=float))
    assert Quaternion(basis[a]) * Quaternion(basis[b]) == expected


@given(unit_quaternions(), unit_quaternions())
def test_product_matches_scipy_composition(q2: Quaternion, q1: Quaternion) -> None:
    # scipy's r2 * r1 also applies r1 first.
    expected = scipy_rotation(q2) * scipy_rotation(q1)
    np.testing.assert_allclose((q2 * q1).to_matrix(), expected.as_matrix(), atol=TOL)


def test_product_matches_trimesh_multiply() -> None:
    a, b = random_unit(200, seed=2), random_unit(200, seed=3)
    expected = np.array([tt.quaternion_multiply(p, q) for p, q in zip(a.wxyz, b.wxyz, strict=True)])
    np.testing.assert_allclose((a * b).wxyz, expected, atol=TOL)


def test_product_is_not_commutative() -> None:
    a = Quaternion.from_axis_angle([1, 0, 0], np.pi / 2)
    b = Quaternion.from_axis_angle([0, 1, 0], np.pi / 2)
    assert not (a * b).same_orientation(b * a)


def test_q2_q1_applies_q1_first() -> None:
    q1, q2 = random_unit(100, seed=4), random_unit(100, seed=5)
    p = np.random.default_rng(6).normal(size=(100, 3))
    np.testing.assert_allclose((q2 * q1).rotate(p), q2.rotate(q1.rotate(p)), atol=TOL)


@given(unit_quaternions(), unit_quaternions(), st.floats(0.1, 10), st.floats(0.1, 10))
def test_modulus_is_multiplicative(a: Quaternion, b: Quaternion, sa: float, sb: float) -> None:
    a, b = a * sa, b * sb
    np.testing.assert_allclose((a * b).norm(), a.norm() * b.norm(), rtol=TOL)


@given(unit_quaternions(), st.floats(0.1, 10))
def test_times_inverse_is_identity(q: Quaternion, scale: float) -> None:
    q = q * scale
    np.testing.assert_allclose((q * q.inverse()).wxyz, [1, 0, 0, 0], atol=TOL)
    np.testing.assert_allclose((q.inverse() * q).wxyz, [1, 0, 0, 0], atol=TOL)


@given(unit_quaternions())
def test_inverse_of_unit_is_conjugate(q: Quaternion) -> None:
    np.testing.assert_allclose(q.inverse().wxyz, q.conjugate().wxyz, atol=TOL)


def test_scalar_arithmetic() -> None:
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    assert q * 2.0 == Quaternion(2.0, 4.0, 6.0, 8.0)
    assert 2.0 * q == q * 2.0
    assert q / 2.0 == Quaternion(0.5, 1.0, 1.5, 2.0)
    assert q + q == q * 2.0
    assert (q - q) == Quaternion(0.0, 0.0, 0.0, 0.0)
    assert -q == Quaternion(-1.0, -2.0, -3.0, -4.0)
    assert q.dot(q) == 30.0
    assert q.norm() == np.sqrt(30.0)
    assert q.conjugate() == Quaternion(1.0, -2.0, -3.0, -4.0)


def test_normalized_is_unit_and_exact_on_unit_input() -> None:
    q = Quaternion(1.0, 2.0, 3.0, 4.0).normalized()
    assert q.is_unit(atol=1e-15)
    unit = random_unit(1000, seed=7)
    assert unit.normalized() == unit
    assert not Quaternion(1.0, 1.0, 0.0, 0.0).is_unit()


# ------------------------------------------------------------------ rotation
@given(unit_quaternions(), points)
def test_rotate_matches_scipy(q: Quaternion, p: np.ndarray) -> None:
    np.testing.assert_allclose(q.rotate(p), scipy_rotation(q).apply(p), atol=1e-11)


def test_rotate_is_the_sandwich_product() -> None:
    q = random_unit(100, seed=8)
    p = np.random.default_rng(9).normal(size=(100, 3))
    sandwich = q * Quaternion(np.zeros(100), p[:, 0], p[:, 1], p[:, 2]) * q.inverse()
    np.testing.assert_allclose(q.rotate(p), sandwich.vector, atol=TOL)
    np.testing.assert_allclose(sandwich.w, 0.0, atol=TOL)


def test_rotate_broadcasts_one_quaternion_over_many_points() -> None:
    q = Quaternion.from_axis_angle([0, 0, 1], np.pi / 2)
    rotated = q.rotate(np.eye(3))
    np.testing.assert_allclose(rotated, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=TOL)


def test_non_unit_quaternion_rotates_as_its_normalisation() -> None:
    """Documented choice: q·p·q⁻¹ does not see the scale of q, and neither does to_matrix."""
    q = random_unit(50, seed=10)
    p = np.random.default_rng(11).normal(size=(50, 3))
    scaled = q * 3.7
    np.testing.assert_allclose(scaled.rotate(p), q.rotate(p), atol=TOL)
    np.testing.assert_allclose(scaled.to_matrix(), q.to_matrix(), atol=TOL)
    np.testing.assert_allclose(rotation_about(scaled, p), rotation_about(q, p), atol=1e-11)


@given(unit_quaternions())
def test_negated_quaternion_is_same_orientation(q: Quaternion) -> None:
    np.testing.assert_allclose((-q).to_matrix(), q.to_matrix(), atol=TOL)
    assert q.same_orientation(-q)
    assert q.angle_to(-q) <= 1e-7


def test_identity_does_nothing() -> None:
    p = np.random.default_rng(12).normal(size=(10, 3))
    np.testing.assert_array_equal(Quaternion.identity().rotate(p), p)
    np.testing.assert_array_equal(Quaternion.identity().to_matrix(), np.eye(3))


@given(unit_quaternions(), points, points)
def test_rotation_about_fixes_the_pivot(q: Quaternion, pivot: np.ndarray, p: np.ndarray) -> None:
    m = rotation_about(q, pivot)
    np.testing.assert_allclose(m @ np.append(pivot, 1.0), np.append(pivot, 1.0), atol=1e-11)
    # and is the chapter's x ↦ q(x − r)q⁻¹ + r everywhere else
    np.testing.assert_allclose((m @ np.append(p, 1.0))[:3], q.rotate(p - pivot) + pivot, atol=1e-11)


def test_rotation_about_broadcasts_pivots() -> None:
    q = random_unit(7, seed=13)
    assert rotation_about(q, np.zeros((7, 3))).shape == (7, 4, 4)
    assert rotation_about(q[0], np.zeros((5, 3))).shape == (5, 4, 4)


def test_basis_is_the_rotated_unit_axes() -> None:
    q = random_unit(20, seed=14)
    right, up, forward = q.basis()
    np.testing.assert_allclose(right, q.rotate(np.array([1.0, 0, 0])), atol=TOL)
    np.testing.assert_allclose(up, q.rotate(np.array([0, 1.0, 0])), atol=TOL)
    np.testing.assert_allclose(forward, q.rotate(np.array([0, 0, 1.0])), atol=TOL)
    np.testing.assert_allclose(np.cross(right, up), forward, atol=TOL)  # right-handed


# --------------------------------------------------------------- axis-angle
@given(axes, angles)
def test_from_axis_angle_matches_scipy_and_trimesh(axis: np.ndarray, angle: float) -> None:
    q = Quaternion.from_axis_angle(axis, angle)
    rotvec = axis / np.linalg.norm(axis) * angle
    np.testing.assert_allclose(q.to_matrix(), Rotation.from_rotvec(rotvec).as_matrix(), atol=TOL)
    np.testing.assert_allclose(q.to_matrix(), tt.rotation_matrix(angle, axis)[:3, :3], atol=TOL)


def test_from_axis_angle_uses_half_angles() -> None:
    q = Quaternion.from_axis_angle([0, 0, 2], 90, degrees=True)
    half = np.sqrt(0.5)
    np.testing.assert_allclose(q.wxyz, [half, 0, 0, half], atol=TOL)


@given(unit_quaternions())
def test_axis_angle_round_trip(q: Quaternion) -> None:
    axis, angle = q.to_axis_angle()
    assert 0.0 <= angle <= np.pi
    np.testing.assert_allclose(np.linalg.norm(axis), 1.0, atol=TOL)
    assert_same_orientation(Quaternion.from_axis_angle(axis, angle), q)


def test_to_axis_angle_of_identity_and_half_turn() -> None:
    axis, angle = Quaternion.identity().to_axis_angle()
    assert angle == 0.0
    np.testing.assert_array_equal(axis, [1, 0, 0])
    axis, angle = Quaternion(0.0, 0.0, -1.0, 0.0).to_axis_angle()
    assert angle == pytest.approx(np.pi, abs=TOL)
    assert abs(axis[1]) == pytest.approx(1.0)


# ------------------------------------------------------------------- matrix
@given(unit_quaternions())
def test_to_matrix_matches_scipy_and_trimesh(q: Quaternion) -> None:
    np.testing.assert_allclose(q.to_matrix(), scipy_rotation(q).as_matrix(), atol=TOL)
    np.testing.assert_allclose(q.to_matrix(), tt.quaternion_matrix(q.wxyz)[:3, :3], atol=TOL)


@given(unit_quaternions())
def test_matrix_round_trip(q: Quaternion) -> None:
    assert_same_orientation(Quaternion.from_matrix(q.to_matrix()), q)


@pytest.mark.parametrize("angle", [np.pi, np.pi - 1e-9, np.pi - 1e-5, np.pi / 2, 1e-9, 0.0])
def test_from_matrix_is_accurate_at_and_near_half_turn(angle: float) -> None:
    rng = np.random.default_rng(15)
    axis = rng.normal(size=(500, 3))
    q = Quaternion.from_axis_angle(axis, angle)
    recovered = Quaternion.from_matrix(q.to_matrix())
    assert_same_orientation(recovered, q)
    np.testing.assert_allclose(recovered.to_matrix(), q.to_matrix(), atol=TOL)


def test_from_matrix_accepts_homogeneous_matrices() -> None:
    q = random_unit(10, seed=16)
    assert_same_orientation(Quaternion.from_matrix(rotation_about(q, np.ones(3))), q)


# -------------------------------------------------------------------- Euler
def test_unity_reference_values() -> None:
    np.testing.assert_allclose(
        Quaternion.from_euler(90, 0, 0).wxyz, [0.7071068, 0.7071068, 0, 0], atol=5e-8
    )
    np.testing.assert_allclose(
        Quaternion.from_euler(0, 45, 45).wxyz,
        [0.8535534, 0.1464466, 0.3535534, 0.3535534],
        atol=5e-8,
    )


@given(degrees, degrees, degrees)
def test_default_order_is_unity_zxy(x: float, y: float, z: float) -> None:
    expected = unity_euler_as_scipy(x, y, z).as_matrix()
    np.testing.assert_allclose(Quaternion.from_euler(x, y, z).to_matrix(), expected, atol=TOL)


@pytest.mark.parametrize("order", ORDERS)
def test_from_euler_matches_scipy_extrinsic(order: str) -> None:
    rng = np.random.default_rng(17)
    x, y, z = rng.uniform(-180, 180, size=(3, 500))
    by_axis = {"X": x, "Y": y, "Z": z}
    expected = Rotation.from_euler(order.lower(), np.stack([by_axis[a] for a in order], -1), True)
    q = Quaternion.from_euler(x, y, z, order)
    np.testing.assert_allclose(q.to_matrix(), expected.as_matrix(), atol=TOL)


@pytest.mark.parametrize("order", ORDERS)
def test_euler_round_trip(order: str) -> None:
    q = random_unit(2000, seed=18)
    x, y, z = q.to_euler(order)
    middle = {"X": x, "Y": y, "Z": z}[order[1]]
    assert np.all(np.abs(middle) <= 90.0)
    assert_same_orientation(Quaternion.from_euler(x, y, z, order), q)


@pytest.mark.parametrize(("order", "middle"), list(itertools.product(ORDERS, [90.0, -90.0])))
def test_gimbal_lock_round_trips_as_matrices(order: str, middle: float) -> None:
    rng = np.random.default_rng(19)
    angles = dict(zip("XYZ", rng.uniform(-180, 180, size=(3, 300)), strict=True))
    angles[order[1]] = np.full(300, middle)
    q = Quaternion.from_euler(angles["X"], angles["Y"], angles["Z"], order)
    x, y, z = q.to_euler(order)
    assert np.all(np.isfinite([x, y, z]))
    np.testing.assert_allclose({"X": x, "Y": y, "Z": z}[order[0]], 0.0)  # documented choice
    np.testing.assert_allclose(
        Quaternion.from_euler(x, y, z, order).to_matrix(), q.to_matrix(), atol=TOL
    )


@pytest.mark.parametrize("x", [90.0, -90.0])
def test_zxy_gimbal_lock_keeps_only_y_minus_or_plus_z(x: float) -> None:
    """In ZXY at x = ±90°, local z lies along world y, so only y ∓ z matters."""
    rng = np.random.default_rng(20)
    y, z = rng.uniform(-180, 180, size=(2, 200))
    sign = 1.0 if x > 0 else -1.0
    shift = rng.uniform(-90, 90, size=200)
    a = Quaternion.from_euler(x, y, z)
    b = Quaternion.from_euler(x, y + shift, z + sign * shift)  # y ∓ z unchanged
    assert np.all(a.same_orientation(b, atol=1e-9))
    c = Quaternion.from_euler(x, y + shift, z - sign * shift)  # y ∓ z changed
    assert not np.any(a.same_orientation(c, atol=1e-6)[np.abs(shift) > 1])
    ex, ey, ez = a.to_euler()
    np.testing.assert_allclose(ex, x)
    np.testing.assert_allclose(ez, 0.0)
    wrapped = (ey - (y - sign * z) + 180.0) % 360.0 - 180.0
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-9)


# ------------------------------------------------------------- orientation
@given(unit_quaternions(), unit_quaternions())
def test_angle_to_matches_scipy_magnitude(a: Quaternion, b: Quaternion) -> None:
    expected = (scipy_rotation(b) * scipy_rotation(a).inv()).magnitude()
    np.testing.assert_allclose(a.angle_to(b), expected, atol=1e-7)


@given(unit_quaternions(), unit_quaternions())
def test_difference_takes_a_to_b(a: Quaternion, b: Quaternion) -> None:
    assert_same_orientation(difference(a, b) * a, b)


# ------------------------------------------------------------ interpolation
def scipy_slerp(a: Quaternion, b: Quaternion, t: float) -> np.ndarray:
    ra, rb = scipy_rotation(a), scipy_rotation(b)
    return np.asarray((ra * Rotation.from_rotvec(t * (ra.inv() * rb).as_rotvec())).as_matrix())


@given(unit_quaternions(), unit_quaternions(), st.floats(0, 1))
def test_slerp_matches_scipy(a: Quaternion, b: Quaternion, t: float) -> None:
    # At exactly 180° apart the two shortest arcs (±90° mid-way) are equally right.
    assume(a.angle_to(b) < np.pi - 1e-6)
    np.testing.assert_allclose(slerp(a, b, t).to_matrix(), scipy_slerp(a, b, t), atol=1e-9)


def test_slerp_matches_trimesh() -> None:
    a, b = random_unit(200, seed=21), random_unit(200, seed=22)
    for t in (0.1, 0.5, 0.9):
        expected = [tt.quaternion_slerp(p, q, t) for p, q in zip(a.wxyz, b.wxyz, strict=True)]
        assert_same_orientation(slerp(a, b, t), Quaternion(np.array(expected)), atol=1e-10)


@given(unit_quaternions(), unit_quaternions())
def test_slerp_endpoints_are_exact(a: Quaternion, b: Quaternion) -> None:
    for interpolate in (slerp, nlerp):
        assert interpolate(a, b, 0.0) == a
        end = interpolate(a, b, 1.0)
        assert end == (b if a.dot(b) >= 0 else -b)
        assert interpolate(a, b, 1.0, shortest=False) == b


def test_slerp_has_constant_angular_speed() -> None:
    a, b = random_unit(50, seed=23), random_unit(50, seed=24)
    t = np.linspace(0, 1, 11)[:, None]
    path = slerp(a, b, t)
    steps = path[1:].angle_to(path[:-1])
    np.testing.assert_allclose(steps, steps[0:1] * np.ones((10, 1)), atol=1e-12)
    np.testing.assert_allclose(steps.sum(axis=0), a.angle_to(b), atol=1e-12)


def test_slerp_takes_the_shortest_path() -> None:
    a, b = random_unit(100, seed=25), random_unit(100, seed=26)
    middle = slerp(a, b, 0.5)
    np.testing.assert_allclose(middle.angle_to(a), a.angle_to(b) / 2, atol=1e-12)
    long_way = slerp(a, b, 0.5, shortest=False)
    flipped = a.dot(b) < 0
    assert np.all(long_way.angle_to(a)[flipped] > a.angle_to(b)[flipped] / 2 + 1e-3)


def test_slerp_of_nearly_equal_quaternions_is_stable() -> None:
    a = random_unit(100, seed=27)
    for gap in (0.0, 1e-15, 1e-9, 1e-6):
        b = (a * Quaternion.from_axis_angle([1, 2, 3], gap)).normalized()
        result = slerp(a, b, 0.25)
        assert np.all(np.isfinite(result.wxyz))
        np.testing.assert_allclose(result.angle_to(a), 0.25 * a.angle_to(b), atol=1e-12)


def test_interpolating_opposite_quaternions_is_never_nan() -> None:
    a = random_unit(100, seed=28)
    t = np.linspace(0, 1, 9)[:, None]
    for interpolate in (slerp, nlerp):
        for shortest in (True, False):
            result = interpolate(a, -a, t, shortest=shortest)
            assert np.all(np.isfinite(result.wxyz))
            assert np.all(result.is_unit(atol=1e-12))
    # without shortest the path still moves at constant speed: a full turn in 4D, 2π in 3D
    path = slerp(a, -a, t, shortest=False)
    np.testing.assert_allclose(path[1:].dot(path[:-1]), np.cos(np.pi / 8), atol=1e-12)


def test_nlerp_equals_slerp_at_zero_half_one_only() -> None:
    a, b = random_unit(200, seed=29), random_unit(200, seed=30)
    for t in (0.0, 0.5, 1.0):
        assert_same_orientation(nlerp(a, b, t), slerp(a, b, t))
    for t in (0.1, 0.25, 0.8):
        gap = nlerp(a, b, t).angle_to(slerp(a, b, t))
        assert np.all(gap[a.angle_to(b) > 0.5] > 1e-4)


def test_slerp_broadcasts_t_over_quaternions() -> None:
    a, b = random_unit(5, seed=31), random_unit(5, seed=32)
    assert slerp(a, b, np.linspace(0, 1, 7)[:, None]).shape == (7, 5)
    assert slerp(a[0], b[0], np.linspace(0, 1, 7)).shape == (7,)


# --------------------------------------------------------------------- drift
def test_norm_drift_over_many_compositions() -> None:
    """10⁴ compositions: without renormalising the norm wanders off by rounding;
    renormalising each step holds it at 1 to a few ulps."""
    steps = 10_000
    step = Quaternion.from_axis_angle([1, 2, 3], 0.001)
    raw, renormalised = Quaternion.identity(), Quaternion.identity()
    for _ in range(steps):
        raw = step * raw
        renormalised = (step * renormalised).normalized()
    raw_drift = abs(float(raw.norm()) - 1.0)
    fixed_drift = abs(float(renormalised.norm()) - 1.0)
    print(f"norm drift after 1e4 compositions: raw {raw_drift:.2e}, renormalised {fixed_drift:.2e}")
    assert raw_drift < steps * 4 * np.finfo(float).eps  # linear growth at worst
    assert fixed_drift <= 4 * np.finfo(float).eps
    expected = Quaternion.from_axis_angle([1, 2, 3], steps * 0.001)
    assert raw.normalized().angle_to(expected) < 1e-9


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: Quaternion.from_axis_angle([0, 0, 0], 1.0), "axis"),
        (lambda: Quaternion(0.0, 0.0, 0.0, 0.0).normalized(), "zero quaternion"),
        (lambda: Quaternion(0.0, 0.0, 0.0, 0.0).inverse(), "zero quaternion"),
        (lambda: Quaternion(0.0, 0.0, 0.0, 0.0).rotate([1, 2, 3]), "zero quaternion"),
        (lambda: Quaternion(0.0, 0.0, 0.0, 0.0).to_matrix(), "zero quaternion"),
        (lambda: Quaternion(np.nan, 0.0, 0.0, 0.0), "finite"),
        (lambda: Quaternion([1.0, np.inf, 0.0, 0.0]), "finite"),
        (lambda: Quaternion.from_axis_angle([1, 0, 0], np.nan), "angle"),
        (lambda: Quaternion([1.0, 2.0, 3.0]), r"\(\.\.\., 4\)"),
        # two components, which no overload takes: that is the point
        (lambda: Quaternion(1.0, 2.0), "Quaternion\\(w, x, y, z\\)"),  # type: ignore[call-overload]
        (lambda: Quaternion.identity().rotate([1.0, 2.0]), "points"),
        (lambda: rotation_about(Quaternion.identity(), [1.0, 2.0]), "pivot"),
        (lambda: Quaternion.from_matrix(np.diag([1.0, 1.0, -1.0])), "reflection"),
        (lambda: Quaternion.from_matrix(2 * np.eye(3)), "not a rotation"),
        (
            lambda: Quaternion.from_matrix([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
            "not a rotation",
        ),
        (lambda: Quaternion.from_matrix(np.eye(2)), "matrix"),
        (lambda: Quaternion.from_euler(0, 0, 0, order="XYX"), "order"),
        (lambda: Quaternion.from_euler(0, np.inf, 0), "y"),
        (lambda: Quaternion.identity() / 0.0, "divisor"),
        (lambda: Quaternion(np.ones(3), np.ones(2), 0.0, 0.0), "broadcast"),
    ],
)
def test_bad_input_names_the_argument(call: Callable[[], object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()


# --------------------------------------------------------------- one quaternion, the same bits
def test_one_quaternion_gives_the_bits_it_gives_inside_an_array() -> None:
    """A single quaternion takes the kernels' scalar path (``_arrays.blockwise``); a
    scene's frames, their goldens and the bit-identical agreement checks rely on it
    giving exactly what the same quaternion gives among many."""
    rng = np.random.default_rng(17)
    qs = Quaternion(rng.normal(size=(64, 4)))
    others = Quaternion(rng.normal(size=(64, 4)))
    # near gimbal lock and at it, for the Euler angles' branch
    locked = Quaternion.from_euler(rng.uniform(-180, 180, 8), [90.0, -90.0] * 4, 0.0)
    points = rng.normal(size=(64, 3))
    batch: dict[str, Callable[[Quaternion, Quaternion, np.ndarray], np.ndarray]] = {
        "product": lambda q, o, p: (q * o).wxyz,
        "rotate": lambda q, o, p: q.rotate(p),
        "to_matrix": lambda q, o, p: q.to_matrix(),
        "from_matrix": lambda q, o, p: Quaternion.from_matrix(q.to_matrix()).wxyz,
        "to_euler": lambda q, o, p: np.stack(q.to_euler(), axis=-1),
        "rotation_about": lambda q, o, p: rotation_about(q, p),
    }
    for name, operation in batch.items():
        many = operation(qs, others, points)
        for i in range(len(many)):
            one = operation(qs[i], others[i], points[i])
            assert one.tobytes() == np.ascontiguousarray(many[i]).tobytes(), (name, i)
    many = np.stack(locked.to_euler(), axis=-1)
    for i in range(len(many)):
        assert np.stack(locked[i].to_euler()).tobytes() == many[i].tobytes()

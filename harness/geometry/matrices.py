"""Rotation matrices: the second, independent way to pose the cube.

This module never imports :mod:`harness.geometry.quaternion` (a test proves it), so a
bug in one path cannot hide in the other.  It keeps the conventions stated at
the top of that module; its matrices act on column vectors.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from harness.geometry._arrays import (
    ROTATION_ATOL,
    as_floats,
    broadcast_shape,
    euler_axes,
    radians,
    rotation_matrices,
    unit_vectors,
)
from harness.geometry.types import FloatArray

__all__ = [
    "axis_angle_from_matrix",
    "basis_slerp",
    "gram_schmidt",
    "matrix_from_axis_angle",
    "matrix_from_euler",
    "matrix_lerp",
    "matrix_slerp",
    "rotation_about",
    "rotation_angle",
    "translation",
]


def matrix_from_axis_angle(
    axis: ArrayLike, angle: ArrayLike, *, degrees: bool = False
) -> FloatArray:
    """Rodrigues' formula R = I + sin θ·K + (1 − cos θ)·K², K the cross-product matrix of n.

    Parameters
    ----------
    axis : array-like, shape (..., 3)
        The axis n ``(x, y, z)``, of any non-zero length.
    angle : array-like, shape (...)
        θ, in radians unless ``degrees``.
    degrees : bool, default False
        Whether ``angle`` is in degrees.

    Returns
    -------
    R : array, shape (..., 3, 3)
        The leading shape is the broadcast of the two.

    Raises
    ------
    ValueError
        If an axis has zero length, an input is not finite, or the shapes do
        not broadcast.
    """
    n = unit_vectors(axis, "axis")
    theta = radians(angle, "angle", degrees=degrees)
    shape = broadcast_shape("axis and angle", n[..., 0], theta)
    n = np.broadcast_to(n, (*shape, 3))
    k = np.zeros((*shape, 3, 3))
    k[..., 0, 1], k[..., 0, 2] = -n[..., 2], n[..., 1]
    k[..., 1, 0], k[..., 1, 2] = n[..., 2], -n[..., 0]
    k[..., 2, 0], k[..., 2, 1] = -n[..., 1], n[..., 0]
    sin = np.sin(theta)[..., None, None]
    versine = (1.0 - np.cos(theta))[..., None, None]
    return np.asarray(np.eye(3) + sin * k + versine * (k @ k))


def matrix_from_euler(
    x: ArrayLike, y: ArrayLike, z: ArrayLike, order: str = "ZXY", *, degrees: bool = True
) -> FloatArray:
    """Compose three elementary rotations about the fixed axes, applied in ``order``.

    For ``"ZXY"``, R = Ry(y)·Rx(x)·Rz(z).

    Parameters
    ----------
    x, y, z : array-like, shape (...)
        The angles about the x, y and z axes, in degrees unless
        ``degrees=False``; they broadcast against each other.
    order : str, default "ZXY"
        Any of the six Tait–Bryan orders, the axes in the order applied
        (lower case accepted).
    degrees : bool, default True
        Whether the angles are in degrees.

    Returns
    -------
    R : array, shape (..., 3, 3)

    Raises
    ------
    ValueError
        If ``order`` is not a Tait–Bryan order, an angle is not finite, or the
        angles do not broadcast.
    """
    axes = euler_axes(order)
    angles = [radians(a, name, degrees=degrees) for a, name in zip((x, y, z), "xyz", strict=True)]
    shape = broadcast_shape("Euler angles", *angles)
    result = np.broadcast_to(np.eye(3), (*shape, 3, 3))
    for axis in axes:
        result = _elementary(axis, np.broadcast_to(angles[axis], shape)) @ result
    return np.asarray(result)


def translation(offset: ArrayLike) -> FloatArray:
    """The homogeneous transform x ↦ x + t.

    Parameters
    ----------
    offset : array-like, shape (..., 3)
        The translation t, ``(x, y, z)``.

    Returns
    -------
    transform : array, shape (..., 4, 4)

    Raises
    ------
    ValueError
        If ``offset`` is not finite or not ``(..., 3)``.
    """
    t = as_floats(offset, "offset", trailing=(3,))
    m = np.zeros((*t.shape[:-1], 4, 4))
    m[..., :, :] = np.eye(4)
    m[..., :3, 3] = t
    return m


def rotation_about(rotation: ArrayLike, pivot: ArrayLike) -> FloatArray:
    """T(r)·R·T(−r): rotate by ``rotation`` about the point ``pivot`` r.

    Parameters
    ----------
    rotation : array-like, shape (..., 3, 3) or (..., 4, 4)
        The rotation R; of a ``4×4`` transform only the upper-left ``3×3``
        block is read.
    pivot : array-like, shape (..., 3)
        The point r the rotation leaves in place, ``(x, y, z)``.

    Returns
    -------
    transform : array, shape (..., 4, 4)
        The leading shape is the broadcast of the two.

    Raises
    ------
    ValueError
        If ``rotation`` is not a rotation matrix (to 1e-6), ``pivot`` is not
        finite or not ``(..., 3)``, or the shapes do not broadcast.
    """
    r3 = rotation_matrices(rotation, "rotation")
    r = as_floats(pivot, "pivot", trailing=(3,))
    shape = broadcast_shape("rotation and pivot", r3[..., 0, 0], r[..., 0])
    homogeneous = np.zeros((*shape, 4, 4))
    homogeneous[..., :3, :3] = r3
    homogeneous[..., 3, 3] = 1.0
    return np.asarray(translation(r) @ homogeneous @ translation(-r))


def axis_angle_from_matrix(
    rotation: ArrayLike, *, atol: float = ROTATION_ATOL
) -> tuple[FloatArray, FloatArray]:
    """The matrix logarithm: the axis and angle of R.

    The angle is atan2(|v|, (tr R − 1)/2) with v the skew part, accurate over
    the whole range.  Up to 90° the axis is v/|v|; beyond it, the axis is read
    from the symmetric part (R + Rᵀ)/2 − cos θ·I = (1 − cos θ)·n·nᵀ, which
    stays accurate at 180° where v vanishes, with its sign taken from v.  At
    0° the axis is undefined and +x is returned.

    Parameters
    ----------
    rotation : array-like, shape (..., 3, 3) or (..., 4, 4)
        The rotations R; of a ``4×4`` transform only the upper-left ``3×3``
        block is read.
    atol : float, default 1e-6
        How far from orthonormal with determinant +1 a matrix may be.

    Returns
    -------
    axis : array, shape (..., 3)
        Unit axes.
    angle : array, shape (...)
        Angles in radians, in [0, π].

    Raises
    ------
    ValueError
        If ``rotation`` is not finite, of neither shape, or not a rotation
        within ``atol``.
    """
    r = rotation_matrices(rotation, "rotation", atol=atol)
    v, sin, cos = _skew_sine_cosine(r)
    angle = np.arctan2(sin, cos)
    near = v / np.where(sin > 0, sin, 1.0)[..., None]
    symmetric = 0.5 * (r + np.swapaxes(r, -1, -2)) - cos[..., None, None] * np.eye(3)
    column = np.argmax(np.diagonal(symmetric, axis1=-2, axis2=-1), axis=-1)
    far = np.take_along_axis(symmetric, column[..., None, None], axis=-1)[..., 0]
    far_length = np.linalg.norm(far, axis=-1, keepdims=True)
    far = far / np.where(far_length > 0, far_length, 1.0)
    far = np.where(np.sum(far * v, axis=-1, keepdims=True) < 0, -far, far)
    axis = np.where((cos < 0)[..., None], far, near)
    axis = np.where((sin == 0)[..., None] & (cos > 0)[..., None], _X_AXIS, axis)
    return axis, angle


def rotation_angle(rotation: ArrayLike, *, atol: float = ROTATION_ATOL) -> FloatArray:
    """The angle of R, the one :func:`axis_angle_from_matrix` returns.

    For when only the angle is wanted: the axis costs most of the logarithm.

    Parameters
    ----------
    rotation : array-like, shape (..., 3, 3) or (..., 4, 4)
        The rotations R.
    atol : float, default 1e-6
        How far from orthonormal with determinant +1 a matrix may be.

    Returns
    -------
    angle : array, shape (...)
        Radians, in [0, π].

    Raises
    ------
    ValueError
        If ``rotation`` is not finite, of neither shape, or not a rotation
        within ``atol``.
    """
    r = rotation_matrices(rotation, "rotation", atol=atol)
    if r.ndim == 2:  # one matrix (every check's rotation gap): its entries as floats
        return np.asarray(np.arctan2(*_sine_cosine_of_one(r.tolist())))
    _, sin, cos = _skew_sine_cosine(r)
    return np.asarray(np.arctan2(sin, cos))


def _sine_cosine_of_one(rows: list[list[float]]) -> tuple[float, float]:
    """:func:`_skew_sine_cosine`'s |v| and cos θ of one matrix, in the order of numpy's
    reductions over its three terms ((first + second) + third: the same bits, which a
    test holds), without numpy's overhead on three-element arrays."""
    (a, b, c), (d, e, f), (g, h, i) = rows
    x, y, z = 0.5 * (h - f), 0.5 * (c - g), 0.5 * (d - b)
    return math.sqrt((x * x + y * y) + z * z), 0.5 * (((a + e) + i) - 1.0)


def _skew_sine_cosine(r: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """v, the skew part of R as a vector, |v| = sin θ, and (tr R − 1)/2 = cos θ."""
    v = 0.5 * np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]],
        axis=-1,
    )
    sin = np.linalg.norm(v, axis=-1)
    cos = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    return v, sin, cos


def matrix_slerp(r0: ArrayLike, r1: ArrayLike, t: ArrayLike) -> FloatArray:
    """R0·exp(t·log(R0ᵀ·R1)): constant-speed interpolation, the matrix twin of slerp.

    Parameters
    ----------
    r0, r1 : array-like, shape (..., 3, 3) or (..., 4, 4)
        The rotations at t = 0 and t = 1.
    t : array-like, shape (...)
        The fractions of the way from ``r0`` to ``r1``.

    Returns
    -------
    R : array, shape (..., 3, 3)

    Raises
    ------
    ValueError
        If ``r0`` or ``r1`` is not a rotation matrix (to 1e-6), ``t`` is not
        finite, or the shapes do not broadcast.
    """
    a = rotation_matrices(r0, "r0")
    b = rotation_matrices(r1, "r1")
    tt = as_floats(t, "t")
    relative = np.swapaxes(a, -1, -2) @ b
    axis, angle = axis_angle_from_matrix(relative)
    return np.asarray(a @ matrix_from_axis_angle(axis, tt * angle))


def gram_schmidt(matrix: ArrayLike) -> FloatArray:
    """Orthonormalise the columns of a matrix in order: x, then y, then z.

    Each column has the projections on the earlier ones removed and is scaled
    to unit length.

    Parameters
    ----------
    matrix : array-like, shape (..., 3, 3)

    Returns
    -------
    orthonormal : array, shape (..., 3, 3)

    Raises
    ------
    ValueError
        If ``matrix`` is not finite or not ``(..., 3, 3)``, or its columns are
        linearly dependent.
    """
    m = as_floats(matrix, "matrix", trailing=(3, 3))
    columns: list[FloatArray] = []
    for index in range(3):
        c = m[..., :, index]
        for previous in columns:
            c = c - np.sum(c * previous, axis=-1, keepdims=True) * previous
        length = np.linalg.norm(c, axis=-1, keepdims=True)
        if np.any(length < 1e-12):
            raise ValueError(
                f"matrix: column {index} is linearly dependent on the earlier ones; "
                "the basis has collapsed and cannot be orthonormalised"
            )
        columns.append(c / length)
    return np.stack(columns, axis=-1)


def matrix_lerp(r0: ArrayLike, r1: ArrayLike, t: ArrayLike) -> FloatArray:
    """Blend the matrices element by element, (1 − t)·R0 + t·R1, then Gram–Schmidt.

    Parameters
    ----------
    r0, r1 : array-like, shape (..., 3, 3) or (..., 4, 4)
        The rotations at t = 0 and t = 1.
    t : array-like, shape (...)
        The fractions of the way from ``r0`` to ``r1``.

    Returns
    -------
    R : array, shape (..., 3, 3)

    Raises
    ------
    ValueError
        If ``r0`` or ``r1`` is not a rotation matrix (to 1e-6), ``t`` is not
        finite, or the blend's columns are linearly dependent (see
        :func:`gram_schmidt`).
    """
    a = rotation_matrices(r0, "r0")
    b = rotation_matrices(r1, "r1")
    tt = as_floats(t, "t")[..., None, None]
    return gram_schmidt((1 - tt) * a + tt * b)


def basis_slerp(r0: ArrayLike, r1: ArrayLike, t: ArrayLike) -> FloatArray:
    """Slerp each basis vector (column) of R0 towards the same column of R1, then Gram–Schmidt.

    The chapter's "another idea".  Each column travels at constant speed on
    its own great circle, so the result is a rotation but generally not the
    one slerp gives mid-way.

    Parameters
    ----------
    r0, r1 : array-like, shape (..., 3, 3) or (..., 4, 4)
        The rotations at t = 0 and t = 1.
    t : array-like, shape (...)
        The fractions of the way from ``r0`` to ``r1``.

    Returns
    -------
    R : array, shape (..., 3, 3)

    Raises
    ------
    ValueError
        If ``r0`` or ``r1`` is not a rotation matrix (to 1e-6), ``t`` is not
        finite, a basis vector turns by 180° (its slerp is undefined), or the
        blended columns are linearly dependent.
    """
    a = rotation_matrices(r0, "r0")
    b = rotation_matrices(r1, "r1")
    tt = as_floats(t, "t")[..., None, None]
    cross = np.linalg.norm(np.cross(a, b, axis=-2), axis=-2, keepdims=True)
    omega = np.arctan2(cross, np.sum(a * b, axis=-2, keepdims=True))
    # sin(kω)/sin(ω) = k·sinc(kω)/sinc(ω): stable when a column does not move.
    sinc = np.sinc(omega / np.pi)
    if np.any(sinc < 1e-12):
        raise ValueError("r0, r1: a basis vector turns by 180°, so its slerp is undefined")
    blended = (
        (1 - tt) * np.sinc((1 - tt) * omega / np.pi) * a + tt * np.sinc(tt * omega / np.pi) * b
    ) / sinc
    return gram_schmidt(blended)


_X_AXIS = np.array([1.0, 0.0, 0.0])


def _elementary(axis: int, angle: FloatArray) -> FloatArray:
    """Rotation by ``angle`` (radians, shape ``(...)``) about x, y or z (0, 1, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    m = np.zeros((*angle.shape, 3, 3))
    m[..., axis, axis] = 1.0
    a, b = [i for i in range(3) if i != axis]
    # For y the (z, x) plane turns, which puts −sin above the diagonal at (2, 0).
    m[..., a, a], m[..., b, b] = c, c
    m[..., a, b], m[..., b, a] = (-s, s) if axis != 1 else (s, -s)
    return m


# The names the matrix path first had (issue #2); kept so that code written
# against them still runs.  New code uses the ``matrix_from_*`` names.
axis_angle_matrix = matrix_from_axis_angle
euler_matrix = matrix_from_euler
about_pivot = rotation_about

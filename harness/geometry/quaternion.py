"""Quaternions for rotating things in 3D.

Conventions, stated once and kept by every function in this module:

* **Scalar first.**  A quaternion is ``(w, x, y, z)`` = w + xi + yj + zk with
  i² = j² = k² = ijk = −1, so ij = k, jk = i, ki = j.
* **Hamilton product.**  ``q2 * q1`` is the Hamilton product; as rotations it
  applies ``q1`` first, then ``q2``.  It is not commutative.
* **Active rotations in a right-handed frame.**  A rotation moves points;
  positive angles turn counter-clockwise when the axis points at the viewer.
* **Radians,** unless a function takes ``degrees=True`` (the Euler functions
  default to degrees, as Unity's ``Quaternion.Euler`` does).
* **Shapes.**  A :class:`Quaternion` holds an array of shape ``(..., 4)``;
  every operation broadcasts over the leading shape ``...`` with numpy.  Points
  and vectors are ``(..., 3)``, matrices ``(..., 3, 3)`` or ``(..., 4, 4)``.
* **Non-unit quaternions.**  Wherever a quaternion stands for a rotation
  (:meth:`~Quaternion.rotate`, :meth:`~Quaternion.to_matrix`,
  :func:`rotation_about`, the conversions and interpolations), any non-zero
  quaternion is accepted and means the rotation of ``q / |q|``.  This is not a
  silent repair: the chapter's p' = q·(0, p)·q⁻¹ is itself unchanged when q is
  scaled, because the inverse cancels the scale.  A zero quaternion has no
  inverse and raises ``ValueError``.
* **Euler angles** are Tait–Bryan angles about the fixed (world) axes.  The
  ``order`` string lists the axes in the order they are applied, so the
  default ``"ZXY"`` — Unity's ``Quaternion.Euler(x, y, z)`` — applies z first,
  then x, then y: R = Ry·Rx·Rz.  Angles are always passed and returned as
  ``(x, y, z)``, whatever the order.
* **Errors.**  A bad input is a ``ValueError`` whose message names the
  argument: not numbers, not finite, the wrong trailing shape, leading shapes
  that do not broadcast, a zero axis or quaternion, a matrix that is not a
  rotation, an unknown ``order``.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

from harness.geometry._arrays import (
    as_floats,
    blockwise,
    broadcast_shape,
    euler_axes,
    radians,
    rotation_matrices,
    scaled_to_unit,
    unit_vectors,
)
from harness.geometry.types import FloatArray

__all__ = [
    "GIMBAL_LOCK_EPS",
    "Quaternion",
    "difference",
    "nlerp",
    "rotation_about",
    "slerp",
]

#: ``to_euler`` treats |cos(middle angle)| below this as gimbal lock.  At
#: sqrt(eps) the two ways of extracting the angles are equally accurate.
GIMBAL_LOCK_EPS = float(np.sqrt(np.finfo(np.float64).eps))

_EPS = float(np.finfo(np.float64).eps)


class Quaternion:
    """One quaternion or an array of them, stored as ``(..., 4)`` in ``(w, x, y, z)``.

    ``Quaternion(w, x, y, z)`` takes four components (scalars or broadcastable
    arrays); ``Quaternion(array)`` takes an array-like of shape ``(..., 4)``.
    Components must be finite.  ``q2 * q1`` is the Hamilton product; ``q * s``,
    ``s * q`` and ``q / s`` scale by real numbers ``s`` of shape ``(...)``; ``+``
    and ``-`` act component-wise; ``==`` compares the components exactly (for
    the orientation, see :meth:`same_orientation`).

    Parameters
    ----------
    *components : array-like or Quaternion
        Either one argument: an array-like of shape ``(..., 4)``, ``(w, x, y, z)``,
        or a :class:`Quaternion` (whose array is shared); or four arguments
        ``w, x, y, z``, array-likes that broadcast to a common shape ``(...)``.

    Raises
    ------
    ValueError
        If a component is not a finite number, the one array's last axis is not
        of length 4, the four components do not broadcast, or neither one nor
        four arguments are given.
    """

    __slots__ = ("_q",)
    __array_priority__ = 1000  # numpy scalars on the left defer to our __rmul__

    _q: FloatArray

    @overload
    def __init__(self, wxyz: ArrayLike | Quaternion, /) -> None: ...
    @overload
    def __init__(self, w: ArrayLike, x: ArrayLike, y: ArrayLike, z: ArrayLike, /) -> None: ...

    def __init__(self, *components: ArrayLike | Quaternion) -> None:
        if len(components) == 1:
            (value,) = components
            if isinstance(value, Quaternion):
                self._q = value._q
                return
            self._q = as_floats(value, "quaternion", trailing=(4,))
        elif len(components) == 4:
            parts = []
            for c, name in zip(components, "wxyz", strict=True):
                if isinstance(c, Quaternion):
                    raise ValueError(f"{name}: expected numbers, got a Quaternion")
                parts.append(as_floats(c, name))
            shape = broadcast_shape("quaternion components", *parts)
            self._q = np.stack([np.broadcast_to(p, shape) for p in parts], axis=-1)
        else:
            raise ValueError(
                f"quaternion: expected Quaternion(w, x, y, z) or Quaternion(array), "
                f"got {len(components)} arguments"
            )

    @classmethod
    def _wrap(cls, array: FloatArray) -> Quaternion:
        """Wrap an array this module computed from finite inputs, skipping the checks."""
        quaternion = cls.__new__(cls)
        quaternion._q = array
        return quaternion

    # ----------------------------------------------------------------- access
    @property
    def wxyz(self) -> FloatArray:
        """The ``(..., 4)`` array of components, scalar first."""
        return self._q

    @property
    def w(self) -> FloatArray:
        """The scalar part, shape ``(...)``."""
        return self._q[..., 0]

    @property
    def x(self) -> FloatArray:
        """The i component, shape ``(...)``."""
        return self._q[..., 1]

    @property
    def y(self) -> FloatArray:
        """The j component, shape ``(...)``."""
        return self._q[..., 2]

    @property
    def z(self) -> FloatArray:
        """The k component, shape ``(...)``."""
        return self._q[..., 3]

    @property
    def vector(self) -> FloatArray:
        """The vector part ``(x, y, z)``, shape ``(..., 3)``."""
        return self._q[..., 1:]

    @property
    def shape(self) -> tuple[int, ...]:
        """The leading shape: ``()`` for one quaternion."""
        return self._q.shape[:-1]

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("a single Quaternion has no len()")
        return self.shape[0]

    def __getitem__(self, index: int | slice | tuple[int | slice, ...]) -> Quaternion:
        if not self.shape:
            raise TypeError("a single Quaternion cannot be indexed")
        key = index if isinstance(index, tuple) else (index,)
        return Quaternion._wrap(self._q[(*key, Ellipsis, slice(None))])

    def __iter__(self) -> Iterator[Quaternion]:
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        if not self.shape:
            w, x, y, z = (float(c) for c in self._q)
            return f"Quaternion({w:.7g}, {x:.7g}, {y:.7g}, {z:.7g})"
        return f"Quaternion(shape={self.shape})"

    def __eq__(self, other: object) -> bool:
        """Exact component-wise equality of the whole array (not orientation: see
        :meth:`same_orientation`)."""
        if not isinstance(other, Quaternion):
            return NotImplemented
        return self._q.shape == other._q.shape and bool(np.array_equal(self._q, other._q))

    __hash__ = None  # type: ignore[assignment]

    @classmethod
    def identity(cls, shape: int | tuple[int, ...] = ()) -> Quaternion:
        """The identity rotation ``(1, 0, 0, 0)``, repeated over ``shape``.

        Parameters
        ----------
        shape : int or tuple of int, default ()
            The leading shape; ``()`` for one quaternion.

        Returns
        -------
        q : Quaternion, shape ``shape``
            Every element ``(1, 0, 0, 0)``.
        """
        leading = (shape,) if isinstance(shape, int) else tuple(shape)
        array = np.zeros((*leading, 4))
        array[..., 0] = 1.0
        return cls._wrap(array)

    # ------------------------------------------------------------- arithmetic
    def __mul__(self, other: Quaternion | ArrayLike) -> Quaternion:
        """Hamilton product with a quaternion, or scaling by a real number."""
        if isinstance(other, Quaternion):
            return Quaternion._wrap(_hamilton(self._q, other._q))
        scale = as_floats(other, "scale")
        return Quaternion._wrap(self._q * scale[..., None])

    def __rmul__(self, other: ArrayLike) -> Quaternion:
        scale = as_floats(other, "scale")
        return Quaternion._wrap(scale[..., None] * self._q)

    def __truediv__(self, other: ArrayLike) -> Quaternion:
        scale = as_floats(other, "divisor")
        if np.any(scale == 0):
            raise ValueError("divisor: cannot divide a quaternion by zero")
        return Quaternion._wrap(self._q / scale[..., None])

    def __add__(self, other: Quaternion) -> Quaternion:
        if not isinstance(other, Quaternion):
            return NotImplemented
        return Quaternion._wrap(self._q + other._q)

    def __sub__(self, other: Quaternion) -> Quaternion:
        if not isinstance(other, Quaternion):
            return NotImplemented
        return Quaternion._wrap(self._q - other._q)

    def __neg__(self) -> Quaternion:
        return Quaternion._wrap(-self._q)

    def conjugate(self) -> Quaternion:
        """The conjugate q* = (w, −x, −y, −z).

        Returns
        -------
        q_star : Quaternion, shape (...)
            The inverse rotation; for a unit q, q⁻¹ itself.
        """
        return Quaternion._wrap(self._q * _CONJUGATE)

    def norm(self) -> FloatArray:
        """The modulus |q| = sqrt(w² + x² + y² + z²).

        Returns
        -------
        norm : array, shape (...)
        """
        return np.sqrt(_sum4(self._q * self._q))

    def dot(self, other: Quaternion) -> FloatArray:
        """The 4D dot product w₁w₂ + x₁x₂ + y₁y₂ + z₁z₂.

        Parameters
        ----------
        other : Quaternion, shape broadcastable with this one's

        Returns
        -------
        dot : array, shape (...)
            The broadcast shape of the two.
        """
        return _sum4(self._q * other._q)

    def inverse(self) -> Quaternion:
        """q⁻¹ = q* / |q|², so that q·q⁻¹ = 1.

        Returns
        -------
        inverse : Quaternion, shape (...)

        Raises
        ------
        ValueError
            If any quaternion is zero.
        """
        squared = _nonzero(self._norm_squared(), "inverse")
        return Quaternion._wrap(self._q * _CONJUGATE / squared[..., None])

    def normalized(self) -> Quaternion:
        """q / |q|.

        A quaternion already unit to within rounding (|q| − 1 within 4 eps) is
        returned unchanged, so normalising is idempotent and exact on unit input.

        Returns
        -------
        unit : Quaternion, shape (...)
            ``self`` itself when every quaternion is unit already.

        Raises
        ------
        ValueError
            If any quaternion is zero.
        """
        norm = np.sqrt(_nonzero(self._norm_squared(), "normalized"))
        already = np.abs(norm - 1.0) <= 4 * _EPS
        if np.all(already):
            return self
        return Quaternion._wrap(np.where(already[..., None], self._q, self._q / norm[..., None]))

    def is_unit(self, atol: float = 1e-9) -> FloatArray:
        """Whether each quaternion is unit: | |q| − 1 | within ``atol``.

        Parameters
        ----------
        atol : float, default 1e-9
            Absolute tolerance on |q|.

        Returns
        -------
        unit : array of bool, shape (...)
        """
        return np.asarray(np.abs(self.norm() - 1.0) <= atol)

    def _norm_squared(self) -> FloatArray:
        """|q|², shape ``(...)``."""
        squared: FloatArray = np.einsum("...i,...i->...", self._q, self._q)
        return squared

    # --------------------------------------------------------------- rotation
    def rotate(self, points: ArrayLike) -> FloatArray:
        """Rotate ``points`` as p' = q·(0, p)·q⁻¹.

        The two Hamilton products are written out with the zero scalar of
        (0, p) and of the result folded in; nothing else is simplified.

        Parameters
        ----------
        points : array-like, shape (..., 3)
            Points or vectors, ``(x, y, z)``; the leading shape broadcasts
            against this quaternion's.

        Returns
        -------
        rotated : array, shape (..., 3)
            The leading shape is the broadcast of the two.

        Raises
        ------
        ValueError
            If ``points`` is not finite or not ``(..., 3)``, the shapes do not
            broadcast, or a quaternion is zero.
        """
        p = as_floats(points, "points", trailing=(3,))
        leading = broadcast_shape("quaternion and points", self._q[..., 0], p[..., 0])
        return blockwise(_sandwich, leading, 3, self._q, p)

    def to_matrix(self) -> FloatArray:
        """The rotation matrix of each quaternion.

        Returns
        -------
        R : array, shape (..., 3, 3)
            Acting on column vectors: ``R @ p`` is ``self.rotate(p)`` (to rounding).

        Raises
        ------
        ValueError
            If a quaternion is zero.
        """
        return blockwise(_matrix_entries, self.shape, 9, self._q).reshape(*self.shape, 3, 3)

    def basis(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The local ``(right, up, forward)`` axes: the images of +x, +y and +z.

        Returns
        -------
        right, up, forward : array, shape (..., 3)
            The columns of :meth:`to_matrix`.

        Raises
        ------
        ValueError
            If a quaternion is zero.
        """
        m = self.to_matrix()
        return m[..., :, 0], m[..., :, 1], m[..., :, 2]

    # ------------------------------------------------------------ conversions
    @classmethod
    def from_axis_angle(
        cls, axis: ArrayLike, angle: ArrayLike, *, degrees: bool = False
    ) -> Quaternion:
        """(cos(θ/2), sin(θ/2)·n): the rotation by θ about the unit axis n.

        Parameters
        ----------
        axis : array-like, shape (..., 3)
            The axis ``(x, y, z)``, of any non-zero length.
        angle : array-like, shape (...)
            θ, in radians unless ``degrees``.
        degrees : bool, default False
            Whether ``angle`` is in degrees.

        Returns
        -------
        q : Quaternion, shape (...)
            Unit; the leading shape is the broadcast of the two.

        Raises
        ------
        ValueError
            If an axis has zero length, an input is not finite, or the shapes
            do not broadcast.
        """
        n = unit_vectors(axis, "axis")
        half = 0.5 * radians(angle, "angle", degrees=degrees)
        shape = broadcast_shape("axis and angle", n[..., 0], half)
        q = np.empty((*shape, 4))
        q[..., 0] = np.cos(half)
        q[..., 1:] = np.sin(half)[..., None] * n
        return cls._wrap(q)

    def to_axis_angle(self) -> tuple[FloatArray, FloatArray]:
        """The axis and angle of each rotation.

        q and −q give the same answer.  For the identity, whose axis is
        undefined, the axis is +x and the angle 0.

        Returns
        -------
        axis : array, shape (..., 3)
            Unit axes.
        angle : array, shape (...)
            Angles in radians, in [0, π].

        Raises
        ------
        ValueError
            If a quaternion is zero.
        """
        q = self.normalized()._q
        q = np.where(q[..., :1] < 0, -q, q)
        largest = np.max(np.abs(q[..., 1:]), axis=-1, keepdims=True)
        turned = largest > 0
        axis = np.where(turned, scaled_to_unit(q[..., 1:], np.where(turned, largest, 1.0)), _X_AXIS)
        sin_half = np.sum(axis * q[..., 1:], axis=-1)  # |vector part|, without underflow
        angle = 2.0 * np.arctan2(sin_half, q[..., 0])
        return axis, angle

    @classmethod
    def from_matrix(cls, matrix: ArrayLike, *, atol: float = 1e-6) -> Quaternion:
        """The unit quaternion (w ≥ 0) of a rotation matrix.

        Shepperd's method: of the four expressions for 4w², 4x², 4y², 4z², it
        takes the largest, so it stays accurate at and near 180°.

        Parameters
        ----------
        matrix : array-like, shape (..., 3, 3) or (..., 4, 4)
            Rotation matrices acting on column vectors; of a ``4×4`` transform
            only the upper-left ``3×3`` block is read.
        atol : float, default 1e-6
            How far from orthonormal with determinant +1 a matrix may be.

        Returns
        -------
        q : Quaternion, shape (...)

        Raises
        ------
        ValueError
            If ``matrix`` is not finite, of neither shape, or not a rotation
            within ``atol`` (a reflection, a scaled or sheared matrix).
        """
        m = rotation_matrices(matrix, "matrix", atol=atol)
        leading = m.shape[:-2]
        return cls._wrap(blockwise(_shepperd, leading, 4, m.reshape(*leading, 9)))

    @classmethod
    def from_euler(
        cls,
        x: ArrayLike,
        y: ArrayLike,
        z: ArrayLike,
        order: str = "ZXY",
        *,
        degrees: bool = True,
    ) -> Quaternion:
        """The rotation of Euler angles ``x, y, z`` about the fixed axes, applied in ``order``.

        With the default order this is Unity's ``Quaternion.Euler(x, y, z)``:
        q = q_y · q_x · q_z.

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
        q : Quaternion, shape (...)
            Unit.

        Raises
        ------
        ValueError
            If ``order`` is not a Tait–Bryan order, an angle is not finite, or
            the angles do not broadcast.
        """
        axes = euler_axes(order)
        angles = [
            radians(a, name, degrees=degrees) for a, name in zip((x, y, z), "xyz", strict=True)
        ]
        shape = broadcast_shape("Euler angles", *angles)
        result: FloatArray | None = None
        for axis in axes:
            half = 0.5 * np.broadcast_to(angles[axis], shape)
            elementary = np.zeros((*shape, 4))
            elementary[..., 0] = np.cos(half)
            elementary[..., 1 + axis] = np.sin(half)
            result = elementary if result is None else _hamilton(elementary, result)
        assert result is not None
        return cls._wrap(result)

    def to_euler(
        self, order: str = "ZXY", *, degrees: bool = True
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Euler angles ``(x, y, z)`` such that ``from_euler(x, y, z, order)`` is this rotation.

        The middle angle of ``order`` lies in [−90°, 90°], the other two in
        (−180°, 180°].  At gimbal lock (|cos(middle)| < :data:`GIMBAL_LOCK_EPS`)
        only the sum or the difference of the outer angles is defined; then
        the first-applied angle is returned as 0 and the last-applied angle
        carries the whole rotation.  For Unity's ZXY at x = ±90° that is
        ``(±90, y ∓ z, 0)``: z is 0 and y holds y ∓ z.  Never NaN.

        Parameters
        ----------
        order : str, default "ZXY"
            Any of the six Tait–Bryan orders, the axes in the order applied.
        degrees : bool, default True
            Whether to return degrees (else radians).

        Returns
        -------
        x, y, z : array, shape (...)
            The angles about the x, y and z axes, whatever the order.

        Raises
        ------
        ValueError
            If ``order`` is not a Tait–Bryan order, or a quaternion is zero.
        """
        axes = euler_axes(order)
        found = blockwise(lambda q: _euler_angles(_matrix_entries(q), axes), self.shape, 3, self._q)
        if degrees:
            found = np.rad2deg(found)
        by_axis = [found[..., axes.index(axis)] for axis in range(3)]
        return by_axis[0], by_axis[1], by_axis[2]

    # ------------------------------------------------------ orientation tests
    def angle_to(self, other: Quaternion) -> FloatArray:
        """The smallest rotation angle taking ``self`` to ``other``.

        q and −q are one orientation, so the angle from q to −q is 0.

        Parameters
        ----------
        other : Quaternion, shape broadcastable with this one's

        Returns
        -------
        angle : array, shape (...)
            Radians, in [0, π].

        Raises
        ------
        ValueError
            If a quaternion of either is zero.
        """
        d = difference(self, other).normalized()._q
        return np.asarray(2.0 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0])))

    def same_orientation(self, other: Quaternion, atol: float = 1e-9) -> FloatArray:
        """Whether ``self`` and ``other`` rotate alike (q ~ −q), within ``atol``.

        Parameters
        ----------
        other : Quaternion, shape broadcastable with this one's
        atol : float, default 1e-9
            The largest :meth:`angle_to` that counts as alike, in radians.

        Returns
        -------
        same : array of bool, shape (...)

        Raises
        ------
        ValueError
            If a quaternion of either is zero.
        """
        return np.asarray(self.angle_to(other) <= atol)


# ------------------------------------------------------------ module functions
def rotation_about(q: Quaternion, pivot: ArrayLike) -> FloatArray:
    """The homogeneous transform x ↦ q·(x − r)·q⁻¹ + r.

    This is the chapter's exercise: rotate about an axis through the point
    ``pivot`` = r.  Written as a matrix, the translation column is
    r − q·r·q⁻¹, so the pivot is left where it is.

    Parameters
    ----------
    q : Quaternion, shape (...)
        The rotation.
    pivot : array-like, shape (..., 3)
        The point r the rotation leaves in place, ``(x, y, z)``.

    Returns
    -------
    transform : array, shape (..., 4, 4)
        Acting on homogeneous column vectors; the leading shape is the
        broadcast of the two.

    Raises
    ------
    ValueError
        If ``pivot`` is not finite or not ``(..., 3)``, the shapes do not
        broadcast, or a quaternion is zero.
    """
    r = as_floats(pivot, "pivot", trailing=(3,))
    rotation = q.to_matrix()
    shape = broadcast_shape("quaternion and pivot", rotation[..., 0, 0], r[..., 0])
    m = np.zeros((*shape, 4, 4))
    m[..., :3, :3] = rotation
    m[..., :3, 3] = r - q.rotate(r)
    m[..., 3, 3] = 1.0
    return m


def difference(a: Quaternion, b: Quaternion) -> Quaternion:
    """The rotation from orientation ``a`` to orientation ``b``: b·a⁻¹.

    Parameters
    ----------
    a, b : Quaternion, shapes that broadcast
        The start and end orientations.

    Returns
    -------
    d : Quaternion, shape (...)
        So that ``d * a == b`` (to rounding).

    Raises
    ------
    ValueError
        If a quaternion of ``a`` is zero.
    """
    return b * a.inverse()


def slerp(a: Quaternion, b: Quaternion, t: ArrayLike, *, shortest: bool = True) -> Quaternion:
    """Spherical linear interpolation from ``a`` (t = 0) to ``b`` (t = 1).

    ``t`` is a scalar or an array; it broadcasts against the quaternions'
    shape.  The angular speed is constant.  With ``shortest`` the sign of ``b``
    is flipped when a·b < 0, so the path takes the shorter way round (and
    t = 1 returns −b, the same orientation as b).

    Inputs are normalised.  t = 0 and t = 1 return the (normalised) endpoints
    exactly.  Near a = b the weights are computed with sinc, which is stable
    down to a = b; when a = −b without ``shortest`` any great circle is a
    shortest one, and the one through a·i is taken.  Never NaN.

    Parameters
    ----------
    a, b : Quaternion, shapes that broadcast
        The orientations at t = 0 and t = 1; any non-zero length.
    t : array-like, shape (...)
        The fractions of the way from ``a`` to ``b``.
    shortest : bool, default True
        Whether to take the shorter way round (flip ``b`` when a·b < 0).

    Returns
    -------
    q : Quaternion, shape (...)
        Unit; the leading shape is the broadcast of ``a``, ``b`` and ``t``.

    Raises
    ------
    ValueError
        If a quaternion of ``a`` or ``b`` is zero, ``t`` is not finite, or
        the shapes do not broadcast.
    """
    qa, qb, tt = _interpolation_inputs(a, b, t, shortest=shortest)
    cos_omega = _sum4(qa * qb)[..., None]
    omega = 2.0 * np.arctan2(
        np.linalg.norm(qa - qb, axis=-1, keepdims=True),
        np.linalg.norm(qa + qb, axis=-1, keepdims=True),
    )
    # Near side (ω < π/2): sin(kω)/sin(ω) = k·sinc(kω)/sinc(ω), stable as ω → 0.
    sinc_omega = np.sinc(omega / np.pi)
    near = (
        (1 - tt) * np.sinc((1 - tt) * omega / np.pi) * qa + tt * np.sinc(tt * omega / np.pi) * qb
    ) / sinc_omega
    # Far side (ω ≥ π/2): walk from a towards the unit vector p ⊥ a in the plane of a and b.
    p = qb - cos_omega * qa
    p_norm = np.linalg.norm(p, axis=-1, keepdims=True)
    p = np.where(p_norm > 1e-12, p / np.where(p_norm > 0, p_norm, 1.0), _perpendicular(qa))
    far = np.cos(tt * omega) * qa + np.sin(tt * omega) * p
    result = np.where(omega < np.pi / 2, near, far)
    return Quaternion._wrap(_exact_endpoints(result, qa, qb, tt))


def nlerp(a: Quaternion, b: Quaternion, t: ArrayLike, *, shortest: bool = True) -> Quaternion:
    """Normalised linear interpolation: ((1 − t)·a + t·b) / |…|.

    Cheaper than :func:`slerp` and on the same great arc, but not at constant
    speed: the two agree at t = 0, ½ and 1 only.  Same conventions as
    :func:`slerp`; where the blend passes through zero (a = −b at t = ½
    without ``shortest``) the slerp point is returned instead.  Never NaN.

    Parameters
    ----------
    a, b : Quaternion, shapes that broadcast
        The orientations at t = 0 and t = 1; any non-zero length.
    t : array-like, shape (...)
        The fractions of the way from ``a`` to ``b``.
    shortest : bool, default True
        Whether to take the shorter way round (flip ``b`` when a·b < 0).

    Returns
    -------
    q : Quaternion, shape (...)
        Unit; the leading shape is the broadcast of ``a``, ``b`` and ``t``.

    Raises
    ------
    ValueError
        If a quaternion of ``a`` or ``b`` is zero, ``t`` is not finite, or
        the shapes do not broadcast.
    """
    qa, qb, tt = _interpolation_inputs(a, b, t, shortest=shortest)
    blend = (1 - tt) * qa + tt * qb
    length = np.linalg.norm(blend, axis=-1, keepdims=True)
    degenerate = length < 1e-12
    if np.any(degenerate):
        fallback = slerp(Quaternion._wrap(qa), Quaternion._wrap(qb), tt[..., 0], shortest=False)._q
        result = np.where(degenerate, fallback, blend / np.where(degenerate, 1.0, length))
    else:
        result = blend / length
    return Quaternion._wrap(_exact_endpoints(result, qa, qb, tt))


# ----------------------------------------------------------------- internals
_CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0])
_X_AXIS = np.array([1.0, 0.0, 0.0])


def _nonzero(squared_norm: FloatArray, operation: str) -> FloatArray:
    """``squared_norm``, or ``ValueError`` naming ``operation`` if any quaternion in it is zero.

    The one zero check of this module: the methods call it on whole arrays, the
    block kernels on each block.
    """
    if not squared_norm.all():
        raise ValueError(
            f"{operation}: undefined for the zero quaternion (it has no rotation and no inverse)"
        )
    return squared_norm


def _sum4(q: FloatArray) -> FloatArray:
    """Sum over the last axis of length 4, unrolled (faster than ``sum(axis=-1)``)."""
    return np.asarray(q[..., 0] + q[..., 1] + q[..., 2] + q[..., 3])


def _hamilton(a: FloatArray, b: FloatArray) -> FloatArray:
    """The Hamilton product a·b of ``(..., 4)`` arrays, scalar first."""
    return blockwise(_hamilton_rows, np.broadcast_shapes(a.shape[:-1], b.shape[:-1]), 4, a, b)


def _hamilton_rows(a: FloatArray, b: FloatArray) -> list[FloatArray]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]


def _sandwich(q: FloatArray, p: FloatArray) -> list[FloatArray]:
    """The vector part of q·(0, p)·q⁻¹, with q⁻¹ = (w, −u)/|q|²."""
    w, x, y, z = q
    px, py, pz = p
    # t = q·(0, p) = (−u·p, w·p + u × p)
    tw = -(x * px + y * py + z * pz)
    tx = w * px + (y * pz - z * py)
    ty = w * py + (z * px - x * pz)
    tz = w * pz + (x * py - y * px)
    # vector part of t·(w, −u) = −t_w·u + w·t_v − t_v × u
    scale = 1.0 / _nonzero(w * w + x * x + y * y + z * z, "rotate")
    return [
        (w * tx - tw * x - (ty * z - tz * y)) * scale,
        (w * ty - tw * y - (tz * x - tx * z)) * scale,
        (w * tz - tw * z - (tx * y - ty * x)) * scale,
    ]


def _matrix_entries(q: FloatArray) -> list[FloatArray]:
    """Row-major entries of the rotation matrix of q/|q|."""
    w, x, y, z = q
    s = 2.0 / _nonzero(w * w + x * x + y * y + z * z, "to_matrix")
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    return [
        1.0 - (yy + zz), xy - wz, xz + wy,
        xy + wz, 1.0 - (xx + zz), yz - wx,
        xz - wy, yz + wx, 1.0 - (xx + yy),
    ]  # fmt: skip


def _shepperd(m: FloatArray) -> list[FloatArray]:
    """Unit quaternion (w ≥ 0) from row-major rotation entries, by Shepperd's method.

    Of 4w², 4x², 4y², 4z² (each 1 ± the diagonal entries) the largest is
    used to divide, so nothing small ever ends up in a denominator.
    """
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = m
    squares = [1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22]
    d21, d02, d10 = m21 - m12, m02 - m20, m10 - m01
    s01, s02, s12 = m01 + m10, m02 + m20, m12 + m21
    # Row k is 4·q_k·(w, x, y, z): exact up to a positive or negative scale.
    rows = [
        [squares[0], d21, d02, d10],
        [d21, squares[1], s01, s02],
        [d02, s01, squares[2], s12],
        [d10, s02, s12, squares[3]],
    ]
    best = np.argmax(np.stack(squares), axis=0)
    q = [np.choose(best, [row[c] for row in rows]) for c in range(4)]
    scale = np.copysign(1.0 / np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), q[0])
    return [c * scale for c in q]


def _perpendicular(q: FloatArray) -> FloatArray:
    """q·i, a unit quaternion orthogonal (in 4D) to the unit quaternion q."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([-x, w, z, -y], axis=-1)


def _interpolation_inputs(
    a: Quaternion, b: Quaternion, t: ArrayLike, *, shortest: bool
) -> tuple[FloatArray, FloatArray, FloatArray]:
    qa, qb = a.normalized()._q, b.normalized()._q
    tt = as_floats(t, "t")
    shape = broadcast_shape("a, b and t", qa[..., 0], qb[..., 0], tt)
    qa = np.broadcast_to(qa, (*shape, 4))
    qb = np.broadcast_to(qb, (*shape, 4))
    if shortest:
        qb = np.where(_sum4(qa * qb)[..., None] < 0, -qb, qb)
    return qa, qb, np.broadcast_to(tt, shape)[..., None]


def _exact_endpoints(
    result: FloatArray, qa: FloatArray, qb: FloatArray, tt: FloatArray
) -> FloatArray:
    return np.asarray(np.where(tt == 0, qa, np.where(tt == 1, qb, result)))


def _euler_angles(entries: list[FloatArray], axes: tuple[int, int, int]) -> list[FloatArray]:
    """Angles [first, middle, last] in radians of R = R_last·R_middle·R_first.

    ``entries`` are R's nine entries in row-major order.  With s the parity of
    the axis permutation, sin(middle) = −s·R[k, i]; away from gimbal lock the
    outer angles come from the row and column of R that hold them alone.
    """
    i, j, k = axes

    def r(row: int, column: int) -> FloatArray:
        return entries[3 * row + column]

    sign = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    cos_middle = np.hypot(r(k, j), r(k, k))
    middle = np.arctan2(-sign * r(k, i), cos_middle)
    locked = cos_middle < GIMBAL_LOCK_EPS
    first = np.where(locked, 0.0, np.arctan2(sign * r(k, j), r(k, k)))
    last = np.where(
        locked,
        np.arctan2(-sign * r(i, j), r(j, j)),
        np.arctan2(sign * r(j, i), r(i, i)),
    )
    return [first, middle, last]

"""Frame kinds: what a scene shows, and every representation it can be rendered from.

A frame holds representation-neutral inputs (a :class:`~harness.geometry.rotations.AxisAngle`
or :class:`~harness.geometry.rotations.Euler`, a pivot, keyframes and t).  Its
:meth:`transforms` builds one ``4×4`` cube transform per representation, each on its
own path; the first representation is the frame's *primary* one, which is
compared with the golden image.  Every transform rotates about ``pivot``.

Words: a *frame kind* such as :class:`Pose` is what a scene declares; a
*transform* is the ``4×4`` homogeneous matrix that places the cube.

=============  ===================================================================
kind           representations (primary first) and how each transform is built
=============  ===================================================================
Pose           ``quaternion``: ``rotation_about(q, pivot)``;
               ``matrix``: ``rotation_about(R, pivot)``, R from harness.geometry.matrices;
               ``euler``: q's Euler angles (``to_euler``, ZXY) rebuilt by ``matrix_from_euler``;
               ``axis_angle``: q's axis and angle (``to_axis_angle``) rebuilt by Rodrigues
DoubleCover    ``q``, ``minus_q`` (−q, the same orientation), ``matrix``
Interpolated   ``slerp``, ``matrix_slerp``, ``nlerp``, ``matrix_lerp``, ``basis_slerp``
Composed       ``product`` (q2·q1), ``sequential`` (transform of q1, then of q2),
               ``matrix`` (R2·R1)
Difference     ``direct`` (the end orientation b), ``difference`` (transform of a,
               then of b·a⁻¹), ``matrix`` (transform of Ra, then of Rb·Raᵀ)
=============  ===================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from harness.geometry import matrices
from harness.geometry._arrays import as_floats
from harness.geometry.quaternion import difference, nlerp, rotation_about, slerp
from harness.geometry.rotations import Rotation
from harness.geometry.types import FloatArray, Vector

__all__ = ["Composed", "Difference", "DoubleCover", "Frame", "Interpolated", "Pose"]

ORIGIN: Vector = (0.0, 0.0, 0.0)


@dataclass(frozen=True, kw_only=True)
class Pose:
    """One rotation about ``pivot``.

    Parameters
    ----------
    name : str
        The frame's name, unique in its scene; its golden's file name.
    rotation : AxisAngle or Euler
        The rotation.
    pivot : tuple of float, shape (3,), default (0, 0, 0)
        The point ``(x, y, z)`` the rotation turns the cube about, in scene units.

    Attributes
    ----------
    representations : tuple of str
        ``("quaternion", "matrix", "euler", "axis_angle")``, primary first.
    """

    name: str
    rotation: Rotation
    pivot: Vector = ORIGIN
    representations: ClassVar[tuple[str, ...]] = ("quaternion", "matrix", "euler", "axis_angle")

    def transforms(self) -> dict[str, FloatArray]:
        """The cube's transform for each representation, each built on its own path.

        Returns
        -------
        transforms : dict of str to array, shape (4, 4)
            One homogeneous transform per name of :attr:`representations`, in
            that order (the module's table says how each is built).

        Raises
        ------
        ValueError
            If an input is invalid (a zero axis, a number that is not finite,
            an unknown Euler order).
        """
        q = self.rotation.quaternion()
        x, y, z = q.to_euler()
        axis, angle = q.to_axis_angle()
        return {
            "quaternion": rotation_about(q, self.pivot),
            "matrix": matrices.rotation_about(self.rotation.matrix(), self.pivot),
            "euler": matrices.rotation_about(matrices.matrix_from_euler(x, y, z), self.pivot),
            "axis_angle": matrices.rotation_about(
                matrices.matrix_from_axis_angle(axis, angle), self.pivot
            ),
        }

    def inputs(self) -> dict[str, Any]:
        """The frame's inputs as its manifest entry records them
        (:mod:`harness.scene.recorded` rebuilds a frame from them).

        Returns
        -------
        inputs : dict
            JSON-ready: ``"kind"``, each rotation as its ``describe()`` records
            it, the other inputs, and ``"pivot"`` as ``[x, y, z]``.
        """
        return {"kind": "pose", **self.rotation.describe(), "pivot": list(self.pivot)}


@dataclass(frozen=True, kw_only=True)
class DoubleCover:
    """q and −q: one orientation, two quaternions.

    Parameters
    ----------
    name : str
        The frame's name, unique in its scene; its golden's file name.
    rotation : AxisAngle or Euler
        The rotation q.
    pivot : tuple of float, shape (3,), default (0, 0, 0)
        The point ``(x, y, z)`` the rotation turns the cube about, in scene units.

    Attributes
    ----------
    representations : tuple of str
        ``("q", "minus_q", "matrix")``, primary first.
    """

    name: str
    rotation: Rotation
    pivot: Vector = ORIGIN
    representations: ClassVar[tuple[str, ...]] = ("q", "minus_q", "matrix")

    def transforms(self) -> dict[str, FloatArray]:
        """The cube's transform for each representation, each built on its own path.

        Returns
        -------
        transforms : dict of str to array, shape (4, 4)
            One homogeneous transform per name of :attr:`representations`, in
            that order (the module's table says how each is built).

        Raises
        ------
        ValueError
            If an input is invalid (a zero axis, a number that is not finite,
            an unknown Euler order).
        """
        q = self.rotation.quaternion()
        return {
            "q": rotation_about(q, self.pivot),
            "minus_q": rotation_about(-q, self.pivot),
            "matrix": matrices.rotation_about(self.rotation.matrix(), self.pivot),
        }

    def inputs(self) -> dict[str, Any]:
        """The frame's inputs as its manifest entry records them
        (:mod:`harness.scene.recorded` rebuilds a frame from them).

        Returns
        -------
        inputs : dict
            JSON-ready: ``"kind"``, each rotation as its ``describe()`` records
            it, the other inputs, and ``"pivot"`` as ``[x, y, z]``.
        """
        return {"kind": "double_cover", **self.rotation.describe(), "pivot": list(self.pivot)}


@dataclass(frozen=True, kw_only=True)
class Interpolated:
    """The orientation a fraction ``t`` of the way from ``start`` to ``end``.

    Parameters
    ----------
    name : str
        The frame's name, unique in its scene; its golden's file name.
    start, end : AxisAngle or Euler
        The orientations at t = 0 and t = 1.
    t : float
        The fraction of the way.
    pivot : tuple of float, shape (3,), default (0, 0, 0)
        The point ``(x, y, z)`` the rotation turns the cube about, in scene units.

    Attributes
    ----------
    representations : tuple of str
        ``("slerp", "matrix_slerp", "nlerp", "matrix_lerp", "basis_slerp")``, primary first.
    """

    name: str
    start: Rotation
    end: Rotation
    t: float
    pivot: Vector = ORIGIN
    representations: ClassVar[tuple[str, ...]] = (
        "slerp",
        "matrix_slerp",
        "nlerp",
        "matrix_lerp",
        "basis_slerp",
    )

    def transforms(self) -> dict[str, FloatArray]:
        """The cube's transform for each representation, each built on its own path.

        Returns
        -------
        transforms : dict of str to array, shape (4, 4)
            One homogeneous transform per name of :attr:`representations`, in
            that order (the module's table says how each is built).

        Raises
        ------
        ValueError
            If an input is invalid (a zero axis, a number that is not finite,
            an unknown Euler order), or an interpolation is undefined (a basis
            vector that ``basis_slerp`` turns by 180°, a ``matrix_lerp`` blend
            whose columns collapse).
        """
        t = float(as_floats(self.t, "t"))
        a, b = self.start.quaternion(), self.end.quaternion()
        ra, rb = self.start.matrix(), self.end.matrix()
        about = matrices.rotation_about
        return {
            "slerp": rotation_about(slerp(a, b, t), self.pivot),
            "matrix_slerp": about(matrices.matrix_slerp(ra, rb, t), self.pivot),
            "nlerp": rotation_about(nlerp(a, b, t), self.pivot),
            "matrix_lerp": about(matrices.matrix_lerp(ra, rb, t), self.pivot),
            "basis_slerp": about(matrices.basis_slerp(ra, rb, t), self.pivot),
        }

    def inputs(self) -> dict[str, Any]:
        """The frame's inputs as its manifest entry records them
        (:mod:`harness.scene.recorded` rebuilds a frame from them).

        Returns
        -------
        inputs : dict
            JSON-ready: ``"kind"``, each rotation as its ``describe()`` records
            it, the other inputs, and ``"pivot"`` as ``[x, y, z]``.
        """
        return {
            "kind": "interpolated",
            "start": self.start.describe(),
            "end": self.end.describe(),
            "t": self.t,
            "pivot": list(self.pivot),
        }


@dataclass(frozen=True, kw_only=True)
class Composed:
    """``first``, then ``then``: the product q2·q1 with q1 = first, q2 = then.

    Parameters
    ----------
    name : str
        The frame's name, unique in its scene; its golden's file name.
    first : AxisAngle or Euler
        The rotation applied first, q1.
    then : AxisAngle or Euler
        The rotation applied after it, q2.
    pivot : tuple of float, shape (3,), default (0, 0, 0)
        The point ``(x, y, z)`` the rotation turns the cube about, in scene units.

    Attributes
    ----------
    representations : tuple of str
        ``("product", "sequential", "matrix")``, primary first.
    """

    name: str
    first: Rotation
    then: Rotation
    pivot: Vector = ORIGIN
    representations: ClassVar[tuple[str, ...]] = ("product", "sequential", "matrix")

    def transforms(self) -> dict[str, FloatArray]:
        """The cube's transform for each representation, each built on its own path.

        Returns
        -------
        transforms : dict of str to array, shape (4, 4)
            One homogeneous transform per name of :attr:`representations`, in
            that order (the module's table says how each is built).

        Raises
        ------
        ValueError
            If an input is invalid (a zero axis, a number that is not finite,
            an unknown Euler order).
        """
        q1, q2 = self.first.quaternion(), self.then.quaternion()
        r1, r2 = self.first.matrix(), self.then.matrix()
        return {
            "product": rotation_about(q2 * q1, self.pivot),
            "sequential": rotation_about(q2, self.pivot) @ rotation_about(q1, self.pivot),
            "matrix": matrices.rotation_about(r2 @ r1, self.pivot),
        }

    def inputs(self) -> dict[str, Any]:
        """The frame's inputs as its manifest entry records them
        (:mod:`harness.scene.recorded` rebuilds a frame from them).

        Returns
        -------
        inputs : dict
            JSON-ready: ``"kind"``, each rotation as its ``describe()`` records
            it, the other inputs, and ``"pivot"`` as ``[x, y, z]``.
        """
        return {
            "kind": "composed",
            "first": self.first.describe(),
            "then": self.then.describe(),
            "pivot": list(self.pivot),
        }


@dataclass(frozen=True, kw_only=True)
class Difference:
    """Orientation ``end`` reached directly, and as ``start`` followed by the difference.

    Parameters
    ----------
    name : str
        The frame's name, unique in its scene; its golden's file name.
    start : AxisAngle or Euler
        The orientation a, from which the difference b·a⁻¹ turns.
    end : AxisAngle or Euler
        The orientation b.
    pivot : tuple of float, shape (3,), default (0, 0, 0)
        The point ``(x, y, z)`` the rotation turns the cube about, in scene units.

    Attributes
    ----------
    representations : tuple of str
        ``("direct", "difference", "matrix")``, primary first.
    """

    name: str
    start: Rotation
    end: Rotation
    pivot: Vector = ORIGIN
    representations: ClassVar[tuple[str, ...]] = ("direct", "difference", "matrix")

    def transforms(self) -> dict[str, FloatArray]:
        """The cube's transform for each representation, each built on its own path.

        Returns
        -------
        transforms : dict of str to array, shape (4, 4)
            One homogeneous transform per name of :attr:`representations`, in
            that order (the module's table says how each is built).

        Raises
        ------
        ValueError
            If an input is invalid (a zero axis, a number that is not finite,
            an unknown Euler order).
        """
        a, b = self.start.quaternion(), self.end.quaternion()
        ra, rb = self.start.matrix(), self.end.matrix()
        about = matrices.rotation_about
        return {
            "direct": rotation_about(b, self.pivot),
            "difference": rotation_about(difference(a, b), self.pivot)
            @ rotation_about(a, self.pivot),
            "matrix": about(rb @ ra.T, self.pivot) @ about(ra, self.pivot),
        }

    def inputs(self) -> dict[str, Any]:
        """The frame's inputs as its manifest entry records them
        (:mod:`harness.scene.recorded` rebuilds a frame from them).

        Returns
        -------
        inputs : dict
            JSON-ready: ``"kind"``, each rotation as its ``describe()`` records
            it, the other inputs, and ``"pivot"`` as ``[x, y, z]``.
        """
        return {
            "kind": "difference",
            "start": self.start.describe(),
            "end": self.end.describe(),
            "pivot": list(self.pivot),
        }


#: Any frame kind: what a :class:`~harness.scene.scene.Scene` holds.
Frame = Pose | DoubleCover | Interpolated | Composed | Difference

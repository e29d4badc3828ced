"""Representation-neutral rotation inputs, as scene scripts write them.

A scene never writes a matrix or a quaternion: it writes an :class:`AxisAngle`
or an :class:`Euler`, and each rendering path builds the rotation from those
inputs on its own: :meth:`quaternion` only through :mod:`harness.geometry.quaternion`,
:meth:`matrix` only through :mod:`harness.geometry.matrices`.  Angles are in degrees;
the conventions are those of :mod:`harness.geometry.quaternion`.

The inputs are checked when a path builds them, not when the script is
loaded, so a bad frame is reported as that frame's error and its neighbours
still render.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from harness.geometry import matrices
from harness.geometry.quaternion import Quaternion
from harness.geometry.types import FloatArray

__all__ = ["AxisAngle", "Euler", "Rotation"]


@dataclass(frozen=True, kw_only=True)
class AxisAngle:
    """A turn of ``angle`` degrees about ``axis``.

    Parameters
    ----------
    axis : tuple of float, shape (3,)
        The axis ``(x, y, z)``, of any non-zero length.
    angle : float
        The angle, in degrees.
    """

    axis: tuple[float, float, float]
    angle: float

    def quaternion(self) -> Quaternion:
        """The rotation, built by :mod:`harness.geometry.quaternion` (``from_axis_angle``).

        Returns
        -------
        q : Quaternion, shape ()
            Unit.

        Raises
        ------
        ValueError
            If ``axis`` has zero length or is not three finite numbers, or
            ``angle`` is not finite.
        """
        return Quaternion.from_axis_angle(self.axis, self.angle, degrees=True)

    def matrix(self) -> FloatArray:
        """The rotation, built by :func:`~harness.geometry.matrices.matrix_from_axis_angle`.

        Returns
        -------
        R : array, shape (3, 3)

        Raises
        ------
        ValueError
            If ``axis`` has zero length or is not three finite numbers, or
            ``angle`` is not finite.
        """
        return matrices.matrix_from_axis_angle(self.axis, self.angle, degrees=True)

    def describe(self) -> dict[str, Any]:
        """The inputs as a frame's manifest entry records them.

        Returns
        -------
        record : dict
            ``{"axis_angle": {"axis": [x, y, z], "angle_deg": angle}}``.
        """
        return {"axis_angle": {"axis": list(self.axis), "angle_deg": self.angle}}


@dataclass(frozen=True, kw_only=True)
class Euler:
    """Euler angles in degrees about the fixed axes, applied in ``order`` (Unity's ZXY).

    Parameters
    ----------
    x, y, z : float
        The angles about the x, y and z axes, in degrees, whatever the order.
    order : str, default "ZXY"
        Any of the six Tait–Bryan orders, the axes in the order applied.
    """

    x: float
    y: float
    z: float
    order: str = "ZXY"

    def quaternion(self) -> Quaternion:
        """The rotation, built by :mod:`harness.geometry.quaternion` (``from_euler``).

        Returns
        -------
        q : Quaternion, shape ()
            Unit.

        Raises
        ------
        ValueError
            If ``order`` is not a Tait–Bryan order or an angle is not finite.
        """
        return Quaternion.from_euler(self.x, self.y, self.z, self.order)

    def matrix(self) -> FloatArray:
        """The rotation, built by :func:`~harness.geometry.matrices.matrix_from_euler`.

        Returns
        -------
        R : array, shape (3, 3)

        Raises
        ------
        ValueError
            If ``order`` is not a Tait–Bryan order or an angle is not finite.
        """
        return matrices.matrix_from_euler(self.x, self.y, self.z, self.order)

    def describe(self) -> dict[str, Any]:
        """The inputs as a frame's manifest entry records them.

        Returns
        -------
        record : dict
            ``{"euler_deg": {"x": x, "y": y, "z": z, "order": order}}``.
        """
        return {"euler_deg": {"x": self.x, "y": self.y, "z": self.z, "order": self.order}}


#: A rotation as a scene script writes it: either representation-neutral input.
Rotation = AxisAngle | Euler

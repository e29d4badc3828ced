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
    """A turn of ``angle`` degrees about ``axis`` (any non-zero length)."""

    axis: tuple[float, float, float]
    angle: float

    def quaternion(self) -> Quaternion:
        return Quaternion.from_axis_angle(self.axis, self.angle, degrees=True)

    def matrix(self) -> FloatArray:
        return matrices.matrix_from_axis_angle(self.axis, self.angle, degrees=True)

    def describe(self) -> dict[str, Any]:
        return {"axis_angle": {"axis": list(self.axis), "angle_deg": self.angle}}


@dataclass(frozen=True, kw_only=True)
class Euler:
    """Euler angles in degrees about the fixed axes, applied in ``order`` (Unity's ZXY)."""

    x: float
    y: float
    z: float
    order: str = "ZXY"

    def quaternion(self) -> Quaternion:
        return Quaternion.from_euler(self.x, self.y, self.z, self.order)

    def matrix(self) -> FloatArray:
        return matrices.matrix_from_euler(self.x, self.y, self.z, self.order)

    def describe(self) -> dict[str, Any]:
        return {"euler_deg": {"x": self.x, "y": self.y, "z": self.z, "order": self.order}}


Rotation = AxisAngle | Euler

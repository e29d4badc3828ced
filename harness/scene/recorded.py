"""Frames rebuilt from the inputs a manifest recorded (the inverse of ``Frame.inputs()``).

``inputs()`` writes a frame kind as ``{"kind": ..., <rotation fields>, "pivot": [x, y, z]}``
with each rotation described by ``Rotation.describe()``: ``{"axis_angle": {"axis",
"angle_deg"}}`` or ``{"euler_deg": {"x", "y", "z", "order"}}``.  Rebuilding lets
the harness show what the golden's frame looked like object by object; the
frame is built with today's code, so it is only as faithful as that code.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from harness.geometry.rotations import AxisAngle, Euler, Rotation
from harness.scene.frames import Composed, Difference, DoubleCover, Frame, Interpolated, Pose


class NotRebuildable(ValueError):
    """The recorded inputs do not describe a frame this version of the harness knows."""


def frame_from_inputs(name: str, inputs: Mapping[str, Any]) -> Frame:
    """The frame ``inputs`` describe, named ``name``; :class:`NotRebuildable` if none."""
    try:
        kind = inputs["kind"]
        pivot = _vector(inputs["pivot"])
        if kind == "pose":
            return Pose(name=name, rotation=rotation_from(inputs), pivot=pivot)
        if kind == "double_cover":
            return DoubleCover(name=name, rotation=rotation_from(inputs), pivot=pivot)
        if kind == "interpolated":
            return Interpolated(
                name=name,
                start=rotation_from(inputs["start"]),
                end=rotation_from(inputs["end"]),
                t=float(inputs["t"]),
                pivot=pivot,
            )
        if kind == "composed":
            return Composed(
                name=name,
                first=rotation_from(inputs["first"]),
                then=rotation_from(inputs["then"]),
                pivot=pivot,
            )
        if kind == "difference":
            return Difference(
                name=name,
                start=rotation_from(inputs["start"]),
                end=rotation_from(inputs["end"]),
                pivot=pivot,
            )
    except (KeyError, TypeError, ValueError) as exc:
        raise NotRebuildable(f"recorded inputs incomplete: {exc!r}") from None
    raise NotRebuildable(f"unknown frame kind {kind!r}")


def rotation_from(described: Mapping[str, Any]) -> Rotation:
    """The rotation ``Rotation.describe()`` wrote."""
    if "axis_angle" in described:
        values = described["axis_angle"]
        return AxisAngle(axis=_vector(values["axis"]), angle=float(values["angle_deg"]))
    if "euler_deg" in described:
        values = described["euler_deg"]
        return Euler(
            x=float(values["x"]),
            y=float(values["y"]),
            z=float(values["z"]),
            order=str(values["order"]),
        )
    raise NotRebuildable(f"no rotation in {sorted(described)}")


def _vector(values: Any) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return x, y, z

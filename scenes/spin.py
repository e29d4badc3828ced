"""Spin: the chapter's exercise.

The cube turns through 360° about an axis that is not aligned with any of
its faces, through a pivot r: once with r inside the cube, once outside it.
Each frame is x ↦ q(x − r)q⁻¹ + r, rendered from the quaternion, the matrix,
the Euler angles and the axis and angle, which must all agree.
"""

from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

AXIS = (1.0, 2.0, 0.5)
PIVOT_INSIDE = (0.2, -0.15, 0.1)
PIVOT_OUTSIDE = (0.8, 0.25, -0.2)  # |x| > 0.5: outside the unit cube
STEP = 15  # degrees: 24 frames per turn

SCENE = Scene(
    name="spin",
    description=__doc__ or "",
    frames=[
        Pose(name=f"{where}_{angle:03d}", rotation=AxisAngle(axis=AXIS, angle=angle), pivot=pivot)
        for where, pivot in (("inside", PIVOT_INSIDE), ("outside", PIVOT_OUTSIDE))
        for angle in range(0, 360, STEP)
    ],
)

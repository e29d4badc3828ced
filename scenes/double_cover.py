"""Double cover: q and −q are the same orientation and render identically."""

from harness.frames import DoubleCover
from harness.rotations import AxisAngle, Euler, Rotation
from harness.scene import Scene

PIVOT = (-0.2, 0.1, 0.25)
ROTATIONS: dict[str, Rotation] = {
    "small": AxisAngle(axis=(1, 1, 1), angle=5),
    "quarter": AxisAngle(axis=(0, 0, 1), angle=90),
    "oblique": AxisAngle(axis=(2, -1, 0.5), angle=135),
    "half_turn": AxisAngle(axis=(0.3, 0.4, 1.2), angle=180),
    "past_half": AxisAngle(axis=(-1, 0.2, 0.7), angle=250),
    "euler": Euler(x=35, y=-110, z=60),
}

SCENE = Scene(
    name="double_cover",
    description=__doc__ or "",
    frames=[DoubleCover(name=name, rotation=r, pivot=PIVOT) for name, r in ROTATIONS.items()],
)

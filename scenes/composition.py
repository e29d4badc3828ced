"""Composition: q2·q1 applies q1 first, and the difference of two orientations.

``ab`` frames show q1 = A then q2 = B; they agree with posing A and then B,
and with R_B·R_A.  The same pair in the other order (``ba``) must render
differently: the product does not commute.  ``difference`` frames reach
orientation b directly and as a followed by b·a⁻¹.
"""

from harness.frames import Composed, Difference, Frame
from harness.rotations import AxisAngle, Euler, Rotation
from harness.scene import Check, Scene, differ, every_representation_agrees

PIVOT = (0.15, 0.1, -0.05)
PAIRS: list[tuple[Rotation, Rotation]] = [
    (AxisAngle(axis=(1, 0, 0), angle=90), AxisAngle(axis=(0, 1, 0), angle=90)),
    (AxisAngle(axis=(1, 1, 0), angle=40), AxisAngle(axis=(0, 0.5, 1), angle=-70)),
    (Euler(x=30, y=-20, z=50), AxisAngle(axis=(-1, 2, 1), angle=120)),
    (AxisAngle(axis=(0.2, -1, 0.4), angle=170), Euler(x=-60, y=45, z=10)),
]

frames: list[Frame] = []
checks: list[Check] = []
for i, (a, b) in enumerate(PAIRS):
    frames.append(Composed(name=f"ab{i}", first=a, then=b, pivot=PIVOT))
    frames.append(Composed(name=f"ba{i}", first=b, then=a, pivot=PIVOT))
    frames.append(Difference(name=f"difference{i}", start=a, end=b, pivot=PIVOT))
    checks.append(differ(f"ab{i}", f"ba{i}"))

SCENE = Scene(
    name="composition",
    description=__doc__ or "",
    frames=frames,
    checks=[*every_representation_agrees(frames), *checks],
)

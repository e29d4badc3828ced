"""Slerp between two keyframes, with nlerp, matrix lerp and basis slerp beside it.

* slerp and ``matrix_slerp`` (R0·exp(t·log(R0ᵀR1))) agree at every t;
* nlerp agrees with slerp at t = 0, ½ and 1, and is measured elsewhere;
* ``matrix_lerp`` and ``basis_slerp`` agree at the endpoints only; the report
  shows how far they drift mid-way.
"""

from harness.frames import Interpolated
from harness.rotations import AxisAngle, Euler
from harness.scene import Scene, agree, measure

START = Euler(x=-20, y=30, z=10)
END = AxisAngle(axis=(0.3, 1.0, -0.6), angle=150)
PIVOT = (0.0, 0.1, 0.0)
STEPS = 8

frames = [
    Interpolated(name=f"t{k:02d}of{STEPS}", start=START, end=END, t=k / STEPS, pivot=PIVOT)
    for k in range(STEPS + 1)
]

checks = []
for k, frame in enumerate(frames):
    endpoint = k in (0, STEPS)
    checks.append(agree(frame.name, f"{frame.name}:matrix_slerp"))
    checks.append(
        (agree if endpoint or 2 * k == STEPS else measure)(frame.name, f"{frame.name}:nlerp")
    )
    for other in ("matrix_lerp", "basis_slerp"):
        checks.append((agree if endpoint else measure)(frame.name, f"{frame.name}:{other}"))

SCENE = Scene(name="slerp", description=__doc__ or "", frames=frames, checks=checks)

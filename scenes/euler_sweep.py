"""Euler sweep: Unity's ZXY order (z first, then x, then y, about the fixed axes).

Each angle is swept on its own, then all three together.  The quaternion
path builds q_y·q_x·q_z; the matrix path composes Ry·Rx·Rz.  The four sweeps
pass through the identity at 0°, and those frames must render alike.
"""

from harness.frames import Pose
from harness.rotations import Euler
from harness.scene import Scene, agree, every_representation_agrees

PIVOT = (0.1, 0.0, -0.1)
SWEEP = range(-135, 181, 45)  # 8 angles; x = ±90 is gimbal lock (see gimbal_lock.py)


def signed(angle: float) -> str:
    """-45 -> "m045", 90 -> "p090": frame names cannot hold signs."""
    return f"{'m' if angle < 0 else 'p'}{abs(angle):03.0f}"


frames = [
    *(Pose(name=f"z_{signed(a)}", rotation=Euler(x=0, y=0, z=a), pivot=PIVOT) for a in SWEEP),
    *(Pose(name=f"x_{signed(a)}", rotation=Euler(x=a, y=0, z=0), pivot=PIVOT) for a in SWEEP),
    *(Pose(name=f"y_{signed(a)}", rotation=Euler(x=0, y=a, z=0), pivot=PIVOT) for a in SWEEP),
    *(
        Pose(name=f"xyz{i}", rotation=Euler(x=a / 3, y=a, z=-a / 2), pivot=PIVOT)
        for i, a in enumerate(SWEEP)
    ),
]

identities = ["z_p000", "x_p000", "y_p000", "xyz3"]

SCENE = Scene(
    name="euler_sweep",
    description=__doc__ or "",
    frames=frames,
    checks=[
        *every_representation_agrees(frames),
        *(agree(identities[0], other) for other in identities[1:]),
    ],
)

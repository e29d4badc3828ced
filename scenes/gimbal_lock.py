"""Gimbal lock in Unity's ZXY order.

At x = 90° the cube's local z axis lies along world y, so z and y turn about
the same axis: only y − z matters (at x = −90°, only y + z).  Frames that
change y and z together, keeping that combination, must render identically;
frames that change it must not.  A quaternion built from the three Euler
rotations is no cure: it composes the same three turns.
"""

from harness.frames import Pose
from harness.rotations import Euler
from harness.scene import Scene, agree, differ, every_representation_agrees

PIVOT = (0.0, 0.0, 0.0)

# (x, y - z for x = 90, or y + z for x = -90): three frames along each family
FAMILIES = {"up30": (90, 30), "up75": (90, 75), "down40": (-90, 40)}
SHIFTS = (0, 35, -80)

frames = []
checks = []
for family, (x, combined) in FAMILIES.items():
    sign = 1 if x > 0 else -1  # x = 90: y - z fixed; x = -90: y + z fixed
    names = []
    for shift in SHIFTS:
        name = f"{family}_shift_{'m' if shift < 0 else 'p'}{abs(shift):02d}"
        frames.append(
            Pose(name=name, rotation=Euler(x=x, y=combined + shift, z=sign * shift), pivot=PIVOT)
        )
        names.append(name)
    checks += [agree(names[0], other) for other in names[1:]]
checks.append(differ("up30_shift_p00", "up75_shift_p00"))

SCENE = Scene(
    name="gimbal_lock",
    description=__doc__ or "",
    frames=frames,
    checks=[*every_representation_agrees(frames), *checks],
)

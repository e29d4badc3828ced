"""What a scene script declares, and the public API scene scripts import.

A scene script in ``scenes/`` assigns ``SCENE``::

    from harness.scene import AxisAngle, Pose, Scene

    SCENE = Scene(
        name="spin",
        frames=[Pose(name=f"deg{a:03d}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=a),
                     pivot=(0.3, -0.2, 0.1)) for a in range(0, 360, 15)],
    )

The names below are re-exported lazily, so that importing a module of this
package (the CLI's loader, say) does not load numpy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from harness.geometry.rotations import AxisAngle, Euler, Rotation
    from harness.scene.frames import Composed, Difference, DoubleCover, Frame, Interpolated, Pose
    from harness.scene.scene import (
        Check,
        Scene,
        agree,
        differ,
        every_representation_agrees,
        measure,
    )
    from harness.scene.tolerance import Tolerance

_HOMES = {
    "AxisAngle": "harness.geometry.rotations",
    "Euler": "harness.geometry.rotations",
    "Rotation": "harness.geometry.rotations",
    "Composed": "harness.scene.frames",
    "Difference": "harness.scene.frames",
    "DoubleCover": "harness.scene.frames",
    "Frame": "harness.scene.frames",
    "Interpolated": "harness.scene.frames",
    "Pose": "harness.scene.frames",
    "Check": "harness.scene.scene",
    "Scene": "harness.scene.scene",
    "agree": "harness.scene.scene",
    "differ": "harness.scene.scene",
    "every_representation_agrees": "harness.scene.scene",
    "measure": "harness.scene.scene",
    "Tolerance": "harness.scene.tolerance",
}

__all__ = [
    "AxisAngle",
    "Check",
    "Composed",
    "Difference",
    "DoubleCover",
    "Euler",
    "Frame",
    "Interpolated",
    "Pose",
    "Rotation",
    "Scene",
    "Tolerance",
    "agree",
    "differ",
    "every_representation_agrees",
    "measure",
]


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module 'harness.scene' has no attribute {name!r}")
    return getattr(importlib.import_module(_HOMES[name]), name)

"""The rotation inputs as scene scripts import them, ``from harness.rotations import
AxisAngle`` (the README's form); they live in :mod:`harness.geometry.rotations`, and
:mod:`harness.scene` re-exports them too."""

from harness.geometry.rotations import AxisAngle, Euler, Rotation

__all__ = ["AxisAngle", "Euler", "Rotation"]

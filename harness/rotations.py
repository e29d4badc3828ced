"""The rotation types scene scripts import as ``harness.rotations`` (kept for scripts
written before :mod:`harness.scene` re-exported them); they live in
:mod:`harness.geometry.rotations`."""

from harness.geometry.rotations import AxisAngle, Euler, Rotation

__all__ = ["AxisAngle", "Euler", "Rotation"]

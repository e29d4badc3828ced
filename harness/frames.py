"""The frame types scene scripts import as ``harness.frames`` (kept for scripts written
before :mod:`harness.scene` re-exported them); they live in :mod:`harness.scene.frames`."""

from harness.scene.frames import Composed, Difference, DoubleCover, Frame, Interpolated, Pose

__all__ = ["Composed", "Difference", "DoubleCover", "Frame", "Interpolated", "Pose"]

"""The frame kinds as scene scripts import them, ``from harness.frames import Pose`` (the
README's form); they live in :mod:`harness.scene.frames`, and :mod:`harness.scene`
re-exports them too."""

from harness.scene.frames import Composed, Difference, DoubleCover, Frame, Interpolated, Pose

__all__ = ["Composed", "Difference", "DoubleCover", "Frame", "Interpolated", "Pose"]

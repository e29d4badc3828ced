"""Every scene and frame against its golden, and every check, through ``harness check``'s code path.

The ``harness_frame`` fixture comes from the project's own pytest plugin
(:mod:`harness.pytest_plugin.plugin`).
"""

from __future__ import annotations

from harness.pytest_plugin.plugin import FrameOutcome


def test_frame_matches_golden_and_representations_agree(harness_frame: FrameOutcome) -> None:
    harness_frame.assert_ok()

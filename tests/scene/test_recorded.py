"""harness.scene.recorded: every frame of the suite rebuilds from its recorded inputs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.scene.loader import Suite
from harness.scene.recorded import NotRebuildable, frame_from_inputs


def test_every_suite_frame_rebuilds_with_the_same_transforms(suite: Suite) -> None:
    kinds = set()
    for loaded in suite.scenes:
        for frame in loaded.scene.frames:
            recorded = json.loads(json.dumps(frame.inputs()))  # as the manifest holds them
            rebuilt = frame_from_inputs(frame.name, recorded)
            kinds.add(recorded["kind"])
            assert type(rebuilt) is type(frame)
            assert rebuilt.inputs() == recorded
            for name, transform in frame.transforms().items():
                np.testing.assert_array_equal(rebuilt.transforms()[name], transform)
    assert kinds == {"pose", "double_cover", "interpolated", "composed", "difference"}


@pytest.mark.parametrize(
    "inputs",
    [
        {},
        {"kind": "spiral", "pivot": [0, 0, 0]},
        {"kind": "pose", "pivot": [0, 0]},
        {"kind": "pose", "pivot": [0, 0, 0], "quaternion": [1, 0, 0, 0]},
        {"kind": "interpolated", "pivot": [0, 0, 0], "t": 0.5},
    ],
)
def test_inputs_that_describe_no_frame_are_not_rebuildable(inputs: dict[str, object]) -> None:
    with pytest.raises(NotRebuildable):
        frame_from_inputs("f", inputs)

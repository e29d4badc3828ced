"""store.json_values: numpy and tuples in, plain JSON out; what has no JSON form is named."""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.errors import SceneError
from harness.store.json_values import plain_json


def test_numpy_scalars_arrays_and_tuples_become_plain_json() -> None:
    value = {
        "angle": np.float32(30.5),
        "count": np.int64(3),
        "flag": np.bool_(True),
        "axis": np.array([1.0, 2.0, 0.5]),
        "pivot": (0.2, np.float64(0.0)),
    }
    plain = plain_json(value, "spin/a: inputs")
    assert plain == {"angle": 30.5, "count": 3, "flag": True, "axis": [1.0, 2.0, 0.5],
                     "pivot": [0.2, 0.0]}  # fmt: skip
    assert [type(v) for v in plain.values()] == [float, int, bool, list, list]
    assert json.loads(json.dumps(plain)) == plain  # round-trips unchanged


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ({"x": object()}, r"spin/a: inputs\.x: a object has no JSON form"),
        ({"x": [float("nan")]}, r"spin/a: inputs\.x\[0\]: nan has no JSON form"),
        ({1: 2}, "keys must be strings"),
    ],
)
def test_what_has_no_json_form_is_named(value: object, message: str) -> None:
    with pytest.raises(SceneError, match=message):
        plain_json(value, "spin/a: inputs")

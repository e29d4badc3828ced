"""Hypothesis strategies and seeded samples shared by the math tests.

Importing this module loads the project's Hypothesis profile: 200 examples,
no deadline, and in CI (``CI`` set) examples derived from each test's name,
so a landing never hangs on a new random draw (run locally to explore).
Every test module that uses Hypothesis imports from here, before its tests
are decorated (``tests/test_strategies.py`` holds this), so that a pytest run
without them never imports Hypothesis (about 0.2 s a process).
"""

from __future__ import annotations

import os

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from harness.geometry.quaternion import Quaternion

settings.register_profile("default", max_examples=200, deadline=None)
settings.register_profile("ci", max_examples=200, deadline=None, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "default")

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)

#: Non-axis-aligned and axis-aligned directions alike, never near zero.
axes = (
    st.tuples(finite, finite, finite).map(np.array).filter(lambda v: bool(np.linalg.norm(v) > 1e-3))
)

angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
degrees = st.floats(-360.0, 360.0, allow_nan=False)
points = st.tuples(*(st.floats(-10.0, 10.0, allow_nan=False),) * 3).map(np.array)


@st.composite
def unit_quaternions(draw: st.DrawFn) -> Quaternion:
    """Unit quaternions, including the awkward ones: w = 0 (180°) and the identity."""
    raw = np.array(draw(st.tuples(finite, finite, finite, finite)))
    if np.linalg.norm(raw) < 1e-3:
        raw = np.array([1.0, 0.0, 0.0, 0.0])
    return Quaternion(raw / np.linalg.norm(raw))


def random_unit(n: int, seed: int) -> Quaternion:
    """``n`` seeded quaternions, uniform over rotations."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    return Quaternion(q / np.linalg.norm(q, axis=-1, keepdims=True))

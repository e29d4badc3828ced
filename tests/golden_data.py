"""Golden test documents under ``tests/data/``: comparing with them, and regenerating them.

A golden document is the JSON the code produced once, reviewed and committed
(as pytest-mpl keeps its JSON summaries).  A test compares what the code
produces now with it: the same keys in the same order, the same lists, the
same strings, integers, booleans and nulls, and floats equal to within a
relative 1e-9 or an absolute 1e-9 (SSIM and PSNR are sums over many pixels,
and angles near zero come out of an arccos: their last bits may depend on
the CPU and the maths library, not on the harness).

To regenerate after an intended change, run::

    HARNESS_REGENERATE_TEST_DATA=1 pytest tests/results/test_model.py

which rewrites the documents and skips the comparisons; review the change
with ``git diff tests/data`` before committing it.  Where ``CI`` is set the
variable is refused, so CI always compares and never rewrites.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

DATA = Path(__file__).resolve().parent / "data"
REGENERATE = "HARNESS_REGENERATE_TEST_DATA"
RELATIVE_TOLERANCE = ABSOLUTE_TOLERANCE = 1e-9


def regenerating() -> bool:
    """Whether this run rewrites the golden documents; never where ``CI`` is set."""
    if os.environ.get(REGENERATE, "") not in ("", "0"):
        if os.environ.get("CI"):
            pytest.fail(
                f"{REGENERATE} is set under CI: golden test data is compared, never rewritten"
            )
        return True
    return False


def assert_matches_document(actual: Any, name: str) -> None:
    """``actual`` (JSON-ready values) is the golden document ``tests/data/<name>``."""
    path = DATA / name
    text = json.dumps(actual, indent=2) + "\n"
    if regenerating():
        path.parent.mkdir(exist_ok=True)
        path.write_text(text, encoding="utf-8")
        pytest.skip(f"regenerated {path}; review it with git diff before committing")
    if not path.is_file():
        pytest.fail(f"{path}: no golden document; create it with {REGENERATE}=1")
    expected = json.loads(path.read_text(encoding="utf-8"))
    differences = list(differences_between(expected, json.loads(text)))
    if differences:
        shown = "\n".join(differences[:25])
        more = f"\n… and {len(differences) - 25} more" if len(differences) > 25 else ""
        pytest.fail(
            f"{path}: differs from what the code produces now:\n{shown}{more}\n"
            f"if the change is intended, regenerate with {REGENERATE}=1 and review git diff"
        )


def differences_between(expected: Any, actual: Any, where: str = "$") -> Iterator[str]:
    """Every place where ``actual`` is not ``expected``, as ``path: expected != actual``."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        if list(expected) != list(actual):
            yield f"{where}: keys {list(expected)} != {list(actual)}"
        for key in expected.keys() & actual.keys():
            yield from differences_between(expected[key], actual[key], f"{where}.{key}")
    elif isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            yield f"{where}: {len(expected)} items != {len(actual)} items"
        for index, (e, a) in enumerate(zip(expected, actual, strict=False)):
            yield from differences_between(e, a, f"{where}[{index}]")
    elif isinstance(expected, float) and isinstance(actual, float):
        if not math.isclose(
            expected, actual, rel_tol=RELATIVE_TOLERANCE, abs_tol=ABSOLUTE_TOLERANCE
        ):
            yield f"{where}: {expected!r} != {actual!r}"
    elif type(expected) is not type(actual) or expected != actual:
        yield f"{where}: {expected!r} != {actual!r}"

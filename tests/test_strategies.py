"""tests/strategies.py: the Hypothesis profile reaches every test that uses Hypothesis."""

from __future__ import annotations

import ast
import os
from pathlib import Path

from hypothesis import settings

import tests.strategies

TESTS = Path(__file__).resolve().parent


def _imports(path: Path) -> list[str]:
    """The modules ``path`` imports, in order, at its top level."""
    names: list[str] = []
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
    return names


def test_every_module_using_hypothesis_imports_the_profile_at_its_top() -> None:
    """``@given`` captures the settings in force when it decorates, so the profile must be
    loaded by then: each user of Hypothesis imports ``tests.strategies`` among its top-level
    imports, which run before any of its functions is decorated."""
    users = [
        path
        for path in sorted(TESTS.rglob("*.py"))
        if path.name != "strategies.py"
        and any(name.split(".")[0] == "hypothesis" for name in _imports(path))
    ]
    assert len(users) >= 3  # the math tests and this one; an empty list would prove nothing
    missing = [p.name for p in users if "tests.strategies" not in _imports(p)]
    assert missing == []


def test_the_profile_is_the_one_for_this_environment() -> None:
    expected = "ci" if os.environ.get("CI") else "default"
    assert settings.get_profile(expected) == settings.default
    assert settings.default.max_examples == 200
    assert settings.default.deadline is None
    assert settings.default.derandomize == bool(os.environ.get("CI"))
    assert tests.strategies.finite is not None

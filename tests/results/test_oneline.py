"""harness.results.oneline: whatever a message holds, it prints as one line."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

import tests.strategies  # noqa: F401  (loads the project's Hypothesis profile)
from harness.results.oneline import one_line


def test_line_breaks_collapse_and_control_characters_are_escaped() -> None:
    assert one_line("cannot read\nPNG read error: IDAT\r\n  bad\n") == (
        "cannot read | PNG read error: IDAT | bad"
    )
    assert one_line("scenes/evil\x1b[2Jname.py: raised") == "scenes/evil\\x1b[2Jname.py: raised"
    assert one_line("a\tb\x00c\x7f") == "a b\\x00c\\x7f"
    assert one_line("plain") == "plain"


@given(st.text())
def test_any_text_is_one_line_without_control_characters(text: str) -> None:
    line = one_line(text)
    assert len(line.splitlines()) <= 1
    assert not any(ord(c) < 32 or 127 <= ord(c) < 160 for c in line)

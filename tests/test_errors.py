"""harness.errors: the exceptions, and names written into their messages as they are."""

from __future__ import annotations

import os

import pytest

from harness.errors import printable


@pytest.mark.parametrize(
    ("name", "shown"),
    [
        ("scenes/bad\nname.py", "scenes/bad\\nname.py"),
        ("a\tb\rc", "a\\tb\\rc"),
        ("evil\x1b[2Jname", "evil\\x1b[2Jname"),
        ("nul\x00 del\x7f c1\x85", "nul\\x00 del\\x7f c1\\x85"),
        ("line\u2028separator", "line\\u2028separator"),
        ("façade-ü.py", "façade-ü.py"),  # printable letters stay as they are
        ("plain_name", "plain_name"),
    ],
)
def test_a_name_is_shown_with_its_unprintable_characters_escaped(name: str, shown: str) -> None:
    assert printable(name) == shown


def test_a_byte_that_was_not_utf8_is_shown_as_that_byte() -> None:
    name = os.fsdecode(b"scenes/caf\xe9.py")  # latin-1 é on a UTF-8 file system
    assert printable(name) == "scenes/caf\\xe9.py"
    printable(name).encode("utf-8")  # printable, so it can be written to any UTF-8 stream


def test_a_path_is_shown_as_its_text() -> None:
    from pathlib import Path

    assert printable(Path("scenes") / "two\nlines.py") == "scenes/two\\nlines.py"
    assert len(printable("x\n\n\ny").splitlines()) == 1

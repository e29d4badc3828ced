"""``--help`` is plain text: no reStructuredText roles or literals (issue #26 §4)."""

from __future__ import annotations

import re

import pytest

from harness.cli import COMMANDS, main

MARKUP = re.compile(r"``|`|:(?:mod|func|class|meth|data|attr|exc|ref):")


@pytest.mark.parametrize("argv", [[], *([name] for name in COMMANDS)], ids=["harness", *COMMANDS])
def test_every_help_is_plain_text(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--help"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("usage: harness")
    assert not MARKUP.search(text), MARKUP.findall(text)

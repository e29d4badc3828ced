"""README.md and the CLI say the same thing (issue #26 §4).

Every ``harness COMMAND`` the README names, in a code block or in inline
code, must be a command, and every option it names for that command must be
in ``harness COMMAND --help``.  The README names options for a command in three
ways, and each is read:

* after the command in the same code line or inline code span
  (``harness check [SCENE…] [--out DIR]``, ``.venv/bin/harness update spin``);
* in inline code that begins with a bare command name and holds an option
  (``accept --from DIR``, ``check --verify``);
* in a sentence of prose, ```check` and `update` also take `-j N` …``: the
  commands in inline code before *take* (or *takes*), the options in inline
  code after it, up to the next such subject; or ```--scenes DIR` … go with
  `list`, `check` …; `--golden DIR` with `accept` …``: the options before
  *with*, the commands after it, less those it says are not included.

The README is read when the tests are collected, so it is held to whatever it
says at the time; each (command, option) pair is a test of its own, named
after both, so a failure says exactly what disagrees.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

import pytest

from harness.cli import COMMANDS, main
from tests.conftest import ROOT

README = ROOT / "README.md"

_FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.MULTILINE | re.DOTALL)
_SPAN = re.compile(r"(?<!`)`([^`\n]+(?:\n[^`\n]+)*)`(?!`)")  # may run onto the next line
_PREFIXED = re.compile(r"(?:^|[\s/])harness\s+([a-z][a-z0-9_-]*)(.*)")
_OPTION = re.compile(r"(?<![\w/.\-])(--?[A-Za-z][\w-]*)")
_TAKE = re.compile(r"((?:`[a-z]+`(?:,\s*|\s+and\s+|\s+or\s+)?)+)\s*(?:also\s+)?takes?\b")
_GOES_WITH = re.compile(r"\bgo(?:es)? with\b")
_SENTENCE = re.compile(r"(?<=[.!?])\s+(?=[A-Z`*(])|\n\s*\n")


@dataclass(frozen=True)
class Mention:
    command: str
    option: str | None  # None: the command alone
    where: str  # the README text it came from

    @property
    def id(self) -> str:
        return f"{self.command} {self.option}" if self.option else self.command


def _options(text: str) -> list[str]:
    """The options in a command's words, up to a shell comment or the next command."""
    words = re.split(r"\s#|&&|\|\||;|\s\|\s", text, maxsplit=1)[0]
    return _OPTION.findall(words)


def _command_mentions(code: str) -> list[Mention]:
    """``harness COMMAND …`` in one code line or span, and ``COMMAND --option …``."""
    found = []
    match = _PREFIXED.search(code)
    if match:
        command, rest = match.groups()
    else:
        first, _, rest = code.strip().partition(" ")
        if first not in COMMANDS or not _options(rest):
            return []
        command = first
    found.append(Mention(command, None, code))
    found += [Mention(command, option, code) for option in _options(rest)]
    return found


def _clauses(prose: str) -> list[str]:
    """The prose's clauses (sentences cut at ``;``), without what parentheses hold: an
    aside ("a script that takes longer", "not `audit`") names nothing a command takes."""
    found = []
    for sentence in _SENTENCE.split(prose):
        previous = None
        while previous != sentence:
            previous, sentence = sentence, re.sub(r"\([^()]*\)", "", sentence)
        found += [clause.strip() for clause in sentence.split(";")]
    return found


def _prose_mentions(prose: str) -> list[Mention]:
    """```list`, `check` … take `--scenes DIR` …``: the commands just before *take*, the
    options after it, up to the next *take* or the end of the clause."""
    found: list[Mention] = []
    for clause in _clauses(prose):
        verbs = list(_TAKE.finditer(clause))
        for verb, following in itertools.zip_longest(verbs, verbs[1:]):
            subjects = [span for span in _SPAN.findall(verb.group(1)) if span in COMMANDS]
            objects = clause[verb.end() : following.start() if following else len(clause)]
            options = [
                option
                for span in _SPAN.findall(objects)
                if span.startswith("-")
                for option in _OPTION.findall(span)
            ]
            found += [Mention(c, o, clause) for c in subjects for o in options]
    return found


def _goes_with_mentions(prose: str) -> list[Mention]:
    """```--scenes DIR` … go with `list`, `check` …; `--golden DIR` with `accept` … (not
    `audit`)``: the options before *with*, the commands after it."""
    found = []
    for sentence in _SENTENCE.split(prose):
        if not _GOES_WITH.search(sentence):
            continue
        for clause in _clauses(sentence):
            parts = re.split(r"\bwith\b", clause, maxsplit=1)
            if len(parts) != 2:
                continue
            before, after = parts
            options = [o for span in _SPAN.findall(before) for o in _OPTION.findall(span)]
            commands = [span for span in _SPAN.findall(after) if span in COMMANDS]
            found += [Mention(c, o, clause) for c in commands for o in options]
    return found


def readme_mentions(text: str) -> list[Mention]:
    """Every command and (command, option) the README names, once each, in order."""
    found: list[Mention] = []
    for block in _FENCE.finditer(text):
        for line in block.group().splitlines()[1:-1]:
            found += _command_mentions(line)
    prose = _FENCE.sub("", text)
    for span in _SPAN.findall(prose):
        found += _command_mentions(" ".join(span.split()))
    found += _prose_mentions(prose)
    found += _goes_with_mentions(prose)
    unique: dict[str, Mention] = {}
    for mention in found:
        unique.setdefault(mention.id, mention)
    return list(unique.values())


MENTIONS = readme_mentions(README.read_text(encoding="utf-8"))
_HELP: dict[str, tuple[int, str]] = {}


def help_of(command: str, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    if command not in _HELP:
        status = main([command, "--help"])
        captured = capsys.readouterr()
        _HELP[command] = (status, captured.out + captured.err)
    return _HELP[command]


def test_the_readme_names_commands_and_options_this_test_can_read() -> None:
    """The parser still finds the README's commands: a rewrite cannot empty this test."""
    commands = {m.command for m in MENTIONS}
    assert {"list", "check", "update", "accept", "audit", "merge"} <= commands, commands
    assert sum(m.option is not None for m in MENTIONS) >= 10


def test_the_parser_reads_each_way_an_option_is_named() -> None:
    text = (
        "| `harness check [SCENE…] [--out DIR]` | render |\n\n"
        "```sh\n.venv/bin/harness update spin   # --not-this, a comment\n```\n\n"
        "`accept --from DIR` promotes. `check` and `update` also take `-j N`/`--jobs` "
        "(one per core; not `--not-this`), `-q`/`--quiet`; `audit` takes `--golden\nDIR`; "
        "the commands that render take `--backend`.\n"
        "`--scenes DIR` (default `scenes`) goes with `list` and `render`; `--golden DIR` "
        "with `merge` (not `diff`).\n"
    )
    assert {m.id for m in readme_mentions(text)} == {
        "check", "check --out", "update", "accept", "accept --from",
        "check -j", "check --jobs", "check -q", "check --quiet", "update -j",
        "update --jobs", "update -q", "update --quiet", "audit --golden",
        "list --scenes", "render --scenes", "merge --golden",
    }  # fmt: skip


@pytest.mark.parametrize("mention", MENTIONS, ids=[m.id for m in MENTIONS])
def test_what_the_readme_names_is_in_the_commands_help(
    mention: Mention, capsys: pytest.CaptureFixture[str]
) -> None:
    status, text = help_of(mention.command, capsys)
    assert status == 0, f"README names `harness {mention.command}` ({mention.where!r}): {text}"
    if mention.option is not None:
        option = re.compile(rf"(?<![\w-]){re.escape(mention.option)}(?![\w-])")
        assert option.search(text), (
            f"README names {mention.option} for `harness {mention.command}` "
            f"({mention.where!r}), which its --help does not list"
        )

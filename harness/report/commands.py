"""The command lines a report shows: the one that ran, and the one that accepts a frame.

A run may record ``argv``, ``program`` (how the harness was invoked, e.g.
``python -m harness``) and ``options`` (``scenes``, ``golden``, ``backend``);
a record may carry its own ``accept_command``.  What is absent is left out
of the command, never guessed.
"""

from __future__ import annotations

import shlex
from typing import Any

from harness.report.sources import ResultsFile


def run_command_line(document: dict[str, Any]) -> str:
    """``argv`` if the run recorded one, else the program and the command's name."""
    argv = document.get("argv")
    if isinstance(argv, list) and argv:
        return shlex.join(str(a) for a in argv)
    return f"{_program(document)} {document.get('command', '')}".strip()


def _program(document: dict[str, Any]) -> str:
    program = document.get("program")
    return program if isinstance(program, str) and program else "harness"


def accept_command(file: ResultsFile, record: dict[str, Any], target: str) -> str:
    """The record's own ``accept_command``, else one built from what the run recorded."""
    recorded = record.get("accept_command")
    if isinstance(recorded, str) and recorded:
        return recorded
    document = file.document
    words = [*shlex.split(_program(document)), "accept", "--from", str(file.folder)]
    options = document.get("options") or {}
    for option in ("scenes", "golden", "backend"):
        if options.get(option):
            words += [f"--{option}", str(options[option])]
    return shlex.join([*words, target])

"""The command lines the report shows: what ran, and the exact command that accepts a frame."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Any

from harness.report.commands import accept_command, run_command_line
from harness.report.sources import ResultsFile


def file(folder: str, **document: Any) -> ResultsFile:
    return ResultsFile(path=Path(folder) / "results.json", document={"schema": 1, **document})


def test_the_accept_command_names_the_out_folder_and_the_frame() -> None:
    command = accept_command(file("harness-out", command="check"), {}, "spin/deg015")
    assert command == "harness accept --from harness-out spin/deg015"


def test_the_accept_command_repeats_the_program_and_options_the_run_recorded() -> None:
    run = file(
        "ci artifact/out",
        program="python -m harness",
        options={"scenes": "my scenes", "golden": "g", "backend": "egl"},
    )
    assert shlex.split(accept_command(run, {}, "a/f1")) == [
        "python", "-m", "harness", "accept", "--from", "ci artifact/out",
        "--scenes", "my scenes", "--golden", "g", "--backend", "egl", "a/f1",
    ]  # fmt: skip


def test_a_record_of_its_own_accept_command_is_used_as_it_is() -> None:
    record = {"accept_command": "python -m harness accept --from x a/f1"}
    assert accept_command(file("out"), record, "a/f1") == record["accept_command"]


def test_the_command_that_ran() -> None:
    assert run_command_line({"command": "check"}) == "harness check"
    assert run_command_line({"command": "check", "program": "python -m harness"}) == (
        "python -m harness check"
    )
    argv = ["harness", "check", "--out", "a folder"]
    assert run_command_line({"command": "check", "argv": argv}) == "harness check --out 'a folder'"

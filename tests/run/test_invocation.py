"""harness.run.invocation: hints that work when pasted, run here as a person would run them."""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from harness.cli import main
from harness.run.invocation import Invocation, program_as_invoked, python_m_harness
from tests.conftest import ROOT, Project


def test_only_options_that_differ_from_the_defaults_are_repeated(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("HARNESS_BACKEND", raising=False)
    assert Invocation().command("update", "spin") == "harness update spin"
    used = Invocation(program="py -m harness", scenes=Path("my scenes"), golden=Path("g"))
    assert (
        used.command("update", "a/b") == "py -m harness update a/b --scenes 'my scenes' --golden g"
    )
    assert Invocation(backend="egl").command("update", "x") == "harness update x --backend egl"
    assert Invocation(backend="osmesa").command("update", "x") == "harness update x"
    monkeypatch.setenv("HARNESS_BACKEND", "egl")  # now osmesa is not what a pasted line gets
    assert (
        Invocation(backend="osmesa").command("update", "x") == "harness update x --backend osmesa"
    )
    assert (
        replace(used, out=Path("o")).accept("a/b")
        == "py -m harness accept --from o a/b --scenes 'my scenes' --golden g"
    )  # accept audits what it promotes: it loads the scenes


def test_the_program_is_named_as_it_can_be_typed_again(tmp_path: Path) -> None:
    assert program_as_invoked("/usr/lib/python3/site-packages/pytest/__main__.py") == "harness"
    script = tmp_path / "bin" / "harness"
    assert program_as_invoked(str(script)) == str(script)  # not on PATH: its path
    python = python_m_harness()
    assert python.endswith(" -m harness")
    assert shlex.split(python)[0] in (sys.executable, os.path.basename(sys.executable))


def run_pasted(line: str, program: str) -> int:
    """Run a printed command line in process, after checking it names ``program``."""
    assert line.startswith(program + " "), line
    return main(shlex.split(line[len(program) :]))


def test_pasted_create_and_accept_hints_work(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40])
    out_dir = project.root / "out dir"  # a space: the hint must quote it
    assert main(["check", *project.args("--out", str(out_dir))], program="harness") == 1
    out = capsys.readouterr().out
    hint = next(line for line in out.splitlines() if "create it with: " in line)
    create = hint.split("create it with: ")[1].split("  ")[0]
    assert create == shlex.join(["harness", "update", "tiny/a000"]) + (
        f" --scenes {shlex.quote(str(project.scenes))} --golden {shlex.quote(str(project.golden))}"
    )
    assert run_pasted(create, "harness") == 0  # creates a000 only
    assert sorted(p.name for p in (project.golden / "tiny").glob("*.png")) == ["a000.png"]
    capsys.readouterr()

    assert main(["check", *project.args("--out", str(out_dir))], program="harness") == 1
    results = json.loads((out_dir / "results.json").read_text())
    (missing,) = [f for f in results["scenes"][0]["frames"] if f["status"] == "missing"]
    assert f"accept with: {missing['accept_command']}" in capsys.readouterr().out
    assert run_pasted(missing["accept_command"], "harness") == 0
    assert main(["check", *project.args("--out", str(out_dir))]) == 0
    capsys.readouterr()


@pytest.mark.slow
def test_python_m_harness_hints_name_python_m_harness_and_run(project: Project) -> None:
    """The real thing: ``python -m harness`` in a shell, and its hint pasted into a shell."""
    project.write_scene("tiny", [0])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "harness", "check", *project.args("--out", str(project.out))]
    done = subprocess.run(command, capture_output=True, text=True, env=env, cwd=project.root)
    assert done.returncode == 1, done.stderr
    hint = done.stdout.split("create it with: ")[1].split("  ")[0]
    assert hint.startswith(python_m_harness() + " update tiny/a000 --scenes ")
    pasted = subprocess.run(
        ["bash", "-c", hint], capture_output=True, text=True, env=env, cwd=project.root
    )
    assert pasted.returncode == 0, pasted.stdout + pasted.stderr
    assert "ADDED   tiny/a000" in pasted.stdout


def test_pasted_regenerate_hints_work(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    """A damaged golden file, and a damaged manifest: each hint, pasted, repairs it."""
    project.write_scene("tiny", [0, 40])
    project.write_scene("other", [0])
    assert main(["update", *project.args()]) == 0
    damaged = project.golden / "tiny" / "a040.png"
    damaged.write_bytes(damaged.read_bytes()[:60])
    (project.golden / "other" / "manifest.json").write_text("{")
    capsys.readouterr()
    assert main(["check", *project.args("--out", str(project.out))], program="harness") == 1
    out = capsys.readouterr().out
    hints = [
        line.split("regenerate with: ")[1] for line in out.splitlines() if "regenerate with" in line
    ]
    assert len(hints) == 2
    assert all(" --golden " in hint for hint in hints)
    for hint in hints:
        assert run_pasted(hint, "harness") == 0
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    capsys.readouterr()

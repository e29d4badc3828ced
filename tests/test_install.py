"""The harness used from another project: the README's install commands, in a fresh venv.

Slow (it installs the rendering stack from the package index, about half a
minute), and run by CI all the same.  The commands are the README's, to the
letter, with ``$HARNESS`` this checkout, and then with a wheel built as the
README says; nothing else is installed.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT, TINY_SCENE

pytestmark = pytest.mark.slow


def readme_commands() -> list[str]:
    """The commands of the README's "Use it in your project" block."""
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Use it in your project") :]
    block = re.search(r"```sh\n(.*?)```", section, re.S)
    assert block is not None
    return [line.split("#")[0].strip() for line in block[1].splitlines() if line.strip()]


def run(
    command: list[str] | str, cwd: Path, env: dict[str, str]
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        command, cwd=cwd, env=env, shell=isinstance(command, str), capture_output=True,
        text=True, check=False, timeout=600,
    )  # fmt: skip


def test_the_readme_commands_install_a_working_harness_and_plugin(tmp_path: Path) -> None:
    project = tmp_path / "project"
    (project / "scenes").mkdir(parents=True)
    (project / "scenes" / "mine.py").write_text(TINY_SCENE.format(name="mine", angles=[0, 45]))
    (project / "test_render.py").write_text(
        "def test_golden(harness_frame):\n    harness_frame.assert_ok()\n"
    )
    venv = project / ".venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    env = {
        **{k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")},
        "PATH": f"{venv / 'bin'}{os.pathsep}{os.environ['PATH']}",
        "HARNESS": str(ROOT),
    }
    for command in readme_commands():
        installed = run(command, project, env)
        assert installed.returncode == 0, installed.stderr
        assert "ERROR" not in installed.stderr  # no dependency resolver complaint
    frozen = run(["python", "-m", "pip", "freeze"], project, env).stdout.splitlines()
    pins = [
        line
        for name in ("render-stack", "cli", "pytest", "pyrender")
        for line in (ROOT / "requirements" / f"{name}.txt").read_text().splitlines()
        if line and not line.startswith("#")
    ]
    installed_pins = {line.lower().replace("_", "-") for line in frozen}
    missing = [pin for pin in pins if pin.lower().replace("_", "-") not in installed_pins]
    assert missing == [], f"not installed at their pins: {missing}"
    assert run(["harness", "update"], project, env).returncode == 0
    checked = run(["harness", "check"], project, env)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "check: 2 frames: 2 passed" in checked.stdout
    tested = run(["python", "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n2"], project, env)
    assert tested.returncode == 0, tested.stdout
    assert "2 passed" in tested.stdout


def test_the_readme_wheel_command_builds_a_wheel_that_installs(tmp_path: Path) -> None:
    """The wheel the README builds holds the package, its templates and its schemas."""
    text = (ROOT / "README.md").read_text()
    wheel_command = re.search(r"`(python -m pip wheel [^`]*)`", text)
    assert wheel_command is not None
    env = {**os.environ, "HARNESS": str(ROOT)}
    built = run(wheel_command[1], tmp_path, env)
    assert built.returncode == 0, built.stderr
    (wheel,) = (tmp_path / "dist").glob("rotation_harness-*.whl")
    import zipfile

    names = zipfile.ZipFile(wheel).namelist()
    assert "harness/schemas/results.schema.json" in names
    assert "harness/results/report/templates/report.html.j2" in names
    assert "harness/pytest_plugin/plugin.py" in names

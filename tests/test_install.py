"""The harness used from another project: the README's two install commands, in a fresh venv.

Slow (it builds the wheel and installs the rendering stack from the package
index, about half a minute), and run by CI all the same.  Versions are held
to this repository's pins through ``PIP_CONSTRAINT`` (without PyOpenGL,
which the second command sets); the commands are the README's, verbatim.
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
    built = subprocess.run(
        [sys.executable, "-m", "build", "--wheel", "--outdir", str(tmp_path / "dist"), str(ROOT)],
        capture_output=True, text=True, check=False, timeout=600,
    )  # fmt: skip
    assert built.returncode == 0, built.stdout + built.stderr
    (wheel,) = (tmp_path / "dist").glob("rotation_harness-*.whl")
    project = tmp_path / "project"
    (project / "scenes").mkdir(parents=True)
    (project / "scenes" / "mine.py").write_text(TINY_SCENE.format(name="mine", angles=[0, 45]))
    (project / "test_render.py").write_text(
        "def test_golden(harness_frame):\n    harness_frame.assert_ok()\n"
    )
    venv = project / ".venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    constraints = tmp_path / "constraints.txt"
    pins = (ROOT / "requirements" / "render-stack.txt").read_text().splitlines()
    pins += (ROOT / "requirements" / "dev.txt").read_text().splitlines()
    constraints.write_text("\n".join(p for p in pins if not p.startswith("PyOpenGL")) + "\n")
    env = {
        **{k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")},
        "PATH": f"{venv / 'bin'}{os.pathsep}{os.environ['PATH']}",
        "PIP_CONSTRAINT": str(constraints),
    }
    first, second = readme_commands()
    installed = run(
        first.replace("rotation_harness-0.1.0-py3-none-any.whl", str(wheel)), project, env
    )
    assert installed.returncode == 0, installed.stderr
    stopped = run(["harness", "check"], project, env)  # pyrender's PyOpenGL 3.1.0, as pip left it
    assert stopped.returncode == 2
    assert stopped.stderr.strip().endswith("run: python -m pip install PyOpenGL==3.1.10")
    assert len(stopped.stderr.strip().splitlines()) == 1
    fixed = run(second, project, env)
    assert fixed.returncode == 0, fixed.stderr
    assert run(["harness", "update"], project, env).returncode == 0
    checked = run(["harness", "check"], project, env)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "check: 2 frames: 2 passed" in checked.stdout
    pytest_pin = next(p for p in pins if p.startswith("pytest=="))
    assert run(["python", "-m", "pip", "install", "-q", pytest_pin], project, env).returncode == 0
    tested = run(["python", "-m", "pytest", "-q", "-p", "no:cacheprovider"], project, env)
    assert tested.returncode == 0, tested.stdout
    assert "2 passed" in tested.stdout

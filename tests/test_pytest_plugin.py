"""harness.pytest_plugin, run by a real pytest in a scratch project.

The inner pytest runs in a separate (spawned) process: its renderer must
not share this one, and a fork of a process with an llvmpipe context hangs.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from harness.cli import main
from tests.conftest import TINY_SCENE

TEST_FILE = """
def test_golden(harness_frame):
    harness_frame.assert_ok()
"""


@pytest.fixture
def scratch(tmp_path: Path) -> Path:
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "tiny.py").write_text(TINY_SCENE.format(name="tiny", angles=[0, 40]))
    (tmp_path / "test_goldens.py").write_text(TEST_FILE)
    (tmp_path / "pytest.ini").write_text("[pytest]\n")
    return tmp_path


def inner_pytest(root: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-v", "-p", "no:cacheprovider", *args],
        cwd=root, capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip


def test_every_frame_is_a_test_that_passes_against_its_golden(scratch: Path) -> None:
    assert (
        main(["update", "--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")])
        == 0
    )
    result = inner_pytest(scratch)
    assert result.returncode == 0, result.stdout
    assert "test_golden[tiny/a000] PASSED" in result.stdout
    assert "test_golden[tiny/a040] PASSED" in result.stdout


def test_a_missing_golden_fails_with_the_command_that_creates_it(scratch: Path) -> None:
    result = inner_pytest(scratch)
    assert result.returncode == 1
    assert "2 failed" in result.stdout
    assert "MISSING tiny/a000  no golden" in result.stdout
    assert "accept with" not in result.stdout  # the plugin writes no results.json to accept from
    hint = result.stdout.split("create it with: ")[1].split("  ")[0].splitlines()[0]
    assert hint.startswith("harness update tiny/a000 --scenes ")
    assert main(shlex.split(hint)[1:]) == 0  # pasted, it works from anywhere
    assert (scratch / "golden" / "tiny" / "a000.png").is_file()


def test_a_corrupt_manifest_fails_every_frame_of_its_scene_as_check_does(scratch: Path) -> None:
    argv = ["--scenes", str(scratch / "scenes"), "--golden", str(scratch / "golden")]
    assert main(["update", *argv]) == 0
    (scratch / "golden" / "tiny" / "manifest.json").write_bytes(b"\xff\xfe not a manifest")
    result = inner_pytest(scratch)
    assert result.returncode == 1
    assert "2 failed" in result.stdout
    assert "corrupt manifest (not UTF-8 text" in result.stdout


def test_options_point_at_other_folders(scratch: Path) -> None:
    (scratch / "scenes").rename(scratch / "elsewhere")
    assert (
        main(["update", "--scenes", str(scratch / "elsewhere"), "--golden", str(scratch / "gold")])
        == 0
    )
    result = inner_pytest(scratch, "--harness-scenes", "elsewhere", "--harness-golden", "gold")
    assert result.returncode == 0, result.stdout
    assert "2 passed" in result.stdout


def test_importing_harness_never_imports_pytest_or_opengl() -> None:
    code = (
        "import sys, harness, harness.quaternion, harness.matrices, harness.runner, harness.cli; "
        "bad = [m for m in ('pytest', 'OpenGL', 'pyrender') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stdout

"""harness.scene.loader: scene scripts, and every way one can be broken."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.errors import SceneError
from harness.scene.loader import Suite, load_scene, load_suite
from tests.conftest import ROOT, Project


def test_project_scenes_all_load(suite: Suite) -> None:
    """Every script in scenes/ loads, one scene each, with names of their own."""
    assert suite.failures == ()
    scripts = sorted((ROOT / "scenes").glob("*.py"))
    assert scripts
    assert sorted(s.script for s in suite.scenes) == scripts
    assert len(set(suite.names)) == len(scripts)


@pytest.mark.parametrize(
    ("source", "message"),
    [
        ("SCENE = (\n", r"bad\.py:1: does not parse"),
        ("x = 1\nraise ValueError('boom')\n", r"bad\.py:2: raised ValueError: boom"),
        ("import no_such_module_here\n", r"bad\.py:1: raised ModuleNotFoundError"),
        ("SCENE = 42\n", r"must assign a harness\.scene\.Scene to SCENE, found int"),
        ("x = 1\n", r"found NoneType"),
        (
            "from harness.scene.scene import Scene\nSCENE = Scene(name='bad', frames=[])\n",
            r"bad\.py: scene 'bad': has no frames",
        ),
    ],
)
def test_broken_script_is_a_scene_error_naming_the_file(
    project: Project, source: str, message: str
) -> None:
    path = project.write_script("bad", source)
    with pytest.raises(SceneError, match=message):
        load_scene(path)


def test_one_broken_script_does_not_stop_the_others(project: Project) -> None:
    project.write_scene("good")
    project.write_script("bad", "raise RuntimeError('nope')\n")
    project.write_script("_helpers", "raise RuntimeError('never loaded')\n")
    suite = load_suite(project.scenes)
    assert suite.names == ["good"]
    assert [f.name for f in suite.failures] == ["bad"]
    assert "RuntimeError: nope" in suite.failures[0].message


def test_a_suite_finds_a_scene_or_its_load_failure_by_name(project: Project) -> None:
    project.write_scene("good")
    project.write_script("bad", "raise RuntimeError('nope')\n")
    suite = load_suite(project.scenes)
    found = suite.get("good")
    assert found is not None
    assert found.scene.name == "good"
    assert found.script == project.scenes / "good.py"
    assert suite.get("bad") is None
    failure = suite.failure("bad")
    assert failure is not None
    assert failure.script == project.scenes / "bad.py"
    assert suite.failure("good") is None
    assert suite.get("nowhere") is None
    assert suite.failure("nowhere") is None


def test_two_scripts_claiming_one_name_are_both_errors(project: Project) -> None:
    project.write_scene("twin", file="first")
    project.write_scene("twin", file="second")
    project.write_scene("other")
    suite = load_suite(project.scenes)
    assert suite.names == ["other"]
    assert sorted(f.script.name for f in suite.failures) == ["first.py", "second.py"]
    assert all("'twin' is declared by both" in f.message for f in suite.failures)
    assert {f.name for f in suite.failures} == {"twin"}  # known by the name both claim
    assert suite.failure("twin") is not None


@pytest.mark.parametrize(
    ("source", "message"),
    [
        ("import sys\nsys.exit(0)\n", r"bad\.py:2: raised SystemExit: 0"),
        ("raise SystemExit(3)\n", r"bad\.py:1: raised SystemExit: 3"),
        ("raise GeneratorExit('x')\n", r"bad\.py:1: raised GeneratorExit: x"),
    ],
)
def test_a_script_that_exits_is_its_own_error(project: Project, source: str, message: str) -> None:
    path = project.write_script("bad", source)
    with pytest.raises(SceneError, match=message):
        load_scene(path)


def test_a_real_ctrl_c_while_loading_still_stops_the_run(project: Project) -> None:
    path = project.write_script("bad", "raise KeyboardInterrupt\n")
    with pytest.raises(KeyboardInterrupt):
        load_scene(path)


def test_a_script_that_forces_another_opengl_platform_is_its_error(project: Project) -> None:
    import os

    before = os.environ.get("PYOPENGL_PLATFORM")
    path = project.write_script("bad", "import os\nos.environ['PYOPENGL_PLATFORM'] = 'glx'\n")
    with pytest.raises(SceneError, match=r"bad\.py: sets PYOPENGL_PLATFORM"):
        load_scene(path)
    assert os.environ.get("PYOPENGL_PLATFORM") == before


def test_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="scene folder not found"):
        load_suite(tmp_path / "nowhere")


def test_a_script_whose_file_name_holds_control_characters_is_named_escaped(
    project: Project,
) -> None:
    """Its message, and so its ERROR line, stays one line (issue #24)."""
    project.write_script("bad\nname\x1b[31m", "raise ValueError('no')\n")
    (failure,) = load_suite(project.scenes).failures
    assert failure.name == "bad\nname\x1b[31m"  # the name as the file system spells it
    assert "\n" not in failure.message
    assert "\x1b" not in failure.message
    assert "bad\\nname\\x1b[31m.py:1: raised ValueError: no" in failure.message

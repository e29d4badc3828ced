"""The scene-facing API: every import the README shows, and what importing it loads.

Scene scripts import ``harness.frames``, ``harness.rotations`` and ``harness.scene``;
each name must stay the very object its defining module holds, and importing any of
them (or ``harness`` itself) in a fresh interpreter must load nothing heavy: no
renderer, no image library, no pytest.
"""

from __future__ import annotations

import importlib
import json
import re
import subprocess
import sys

import pytest

from tests.conftest import ROOT

#: Each public name, where scene scripts import it from, and the module that defines it.
PUBLIC = {
    "harness.frames": {
        "Composed": "harness.scene.frames",
        "Difference": "harness.scene.frames",
        "DoubleCover": "harness.scene.frames",
        "Frame": "harness.scene.frames",
        "Interpolated": "harness.scene.frames",
        "Pose": "harness.scene.frames",
    },
    "harness.rotations": {
        "AxisAngle": "harness.geometry.rotations",
        "Euler": "harness.geometry.rotations",
        "Rotation": "harness.geometry.rotations",
    },
    "harness.scene": {
        "AxisAngle": "harness.geometry.rotations",
        "Euler": "harness.geometry.rotations",
        "Rotation": "harness.geometry.rotations",
        "Composed": "harness.scene.frames",
        "Difference": "harness.scene.frames",
        "DoubleCover": "harness.scene.frames",
        "Frame": "harness.scene.frames",
        "Interpolated": "harness.scene.frames",
        "Pose": "harness.scene.frames",
        "Check": "harness.scene.scene",
        "Scene": "harness.scene.scene",
        "agree": "harness.scene.scene",
        "differ": "harness.scene.scene",
        "every_representation_agrees": "harness.scene.scene",
        "measure": "harness.scene.scene",
        "Tolerance": "harness.scene.tolerance",
    },
}

#: Top-level packages that importing the scene API must not load.
HEAVY = ("pyrender", "OpenGL", "trimesh", "OpenImageIO", "skimage", "scipy", "pytest", "jinja2")

README = (ROOT / "README.md").read_text(encoding="utf-8")
PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)


def readme_imports() -> list[tuple[str, str]]:
    """``(module, name)`` for every ``from harness... import ...`` line of the README's
    Python blocks."""
    found = []
    for block in PYTHON_BLOCKS:
        for module, names in re.findall(r"^from (harness[\w.]*) import (.+)$", block, re.M):
            found += [(module, name.strip()) for name in names.split(",")]
    return found


@pytest.mark.parametrize(
    ("public", "name", "home"),
    [(public, name, home) for public, names in PUBLIC.items() for name, home in names.items()],
)
def test_each_public_name_is_the_object_of_its_defining_module(
    public: str, name: str, home: str
) -> None:
    module = importlib.import_module(public)
    assert name in module.__all__
    assert getattr(module, name) is getattr(importlib.import_module(home), name)


@pytest.mark.parametrize("public", sorted(PUBLIC))
def test_every_name_a_public_module_exports_is_listed_here(public: str) -> None:
    assert sorted(importlib.import_module(public).__all__) == sorted(PUBLIC[public])


def test_the_readme_imports_only_names_listed_here() -> None:
    imports = readme_imports()
    assert ("harness.frames", "Pose") in imports, "the README's scene example has moved"
    assert ("harness.rotations", "AxisAngle") in imports
    assert ("harness.scene", "Scene") in imports
    for module, name in imports:
        assert name in PUBLIC.get(module, {}), f"README: from {module} import {name}"


def test_the_readme_scene_example_runs() -> None:
    (example,) = [block for block in PYTHON_BLOCKS if "SCENE = Scene(" in block]
    namespace: dict[str, object] = {}
    exec(compile(example, "README.md", "exec"), namespace)
    scene = namespace["SCENE"]
    assert type(scene).__name__ == "Scene"


def loaded_by(code: str) -> list[str]:
    """The :data:`HEAVY` packages a fresh interpreter has loaded after running ``code``."""
    probe = (
        f"{code}\n"
        "import json, sys\n"
        "loaded = {name.partition('.')[0] for name in sys.modules}\n"
        f"print(json.dumps(sorted(loaded & set({list(HEAVY)!r}))))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert run.returncode == 0, run.stderr
    heavy: list[str] = json.loads(run.stdout.splitlines()[-1])
    return heavy


@pytest.mark.parametrize(
    "code",
    [
        "import harness",
        "import harness.scene",
        "import harness.frames",
        "import harness.rotations",
        "from harness.scene import *",
    ],
)
def test_importing_the_scene_api_loads_nothing_heavy(code: str) -> None:
    assert loaded_by(code) == []


def test_a_scene_script_and_its_transforms_load_nothing_heavy() -> None:
    (example,) = [block for block in PYTHON_BLOCKS if "SCENE = Scene(" in block]
    code = f"{example}\nfor frame in SCENE.frames:\n    frame.transforms()\n"
    assert loaded_by(code) == []

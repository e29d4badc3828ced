"""Shared test settings and fixtures."""

from __future__ import annotations

import os
import shutil
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:  # imported where used: a pytest run that needs neither does not pay for them
    from harness.scene.loader import Suite
    from harness.store.golden import GoldenStore


ROOT = Path(__file__).resolve().parent.parent

#: What the harness reads from the environment that a CI runner (GitHub Actions sets the
#: first two) or a developer's shell may set.  The tests run as if none of it were set, in
#: this process, its xdist workers and every child they start; a test that needs one sets
#: it itself.  (``PYOPENGL_PLATFORM`` is the harness's own: it sets it for its backend.)
OUTSIDE_SETTINGS = ("GITHUB_ACTIONS", "GITHUB_STEP_SUMMARY", "HARNESS_BACKEND")
for _name in OUTSIDE_SETTINGS:
    os.environ.pop(_name, None)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The ``slow`` tests first, in their order: under ``-n`` the workers start on the
    long ones and share out the short ones after, instead of one worker finishing a
    long test alone at the end."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


TINY_SCENE = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="{name}",
    size=(64, 64),
    frames=[
        Pose(name=f"a{{angle:03d}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=angle),
             pivot=(0.2, 0.0, 0.1))
        for angle in {angles}
    ],
)
"""


@pytest.fixture(scope="session")
def suite() -> Suite:
    """The project's own scenes."""
    from harness.scene.loader import load_suite

    return load_suite(ROOT / "scenes")


@pytest.fixture(scope="session")
def store() -> GoldenStore:
    """The project's committed goldens (read only: tests never write here)."""
    from harness.store.golden import GoldenStore

    return GoldenStore(ROOT / "golden")


class Project:
    """A scratch project: a scenes folder, a golden folder and an output folder."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.scenes = root / "scenes"
        self.golden = root / "golden"
        self.out = root / "out"
        self.scenes.mkdir()

    def write_scene(
        self, name: str, angles: list[int] | None = None, *, file: str | None = None
    ) -> Path:
        path = self.scenes / f"{file or name}.py"
        path.write_text(TINY_SCENE.format(name=name, angles=angles or [0, 40, 90]))
        return path

    def write_script(self, file: str, source: str) -> Path:
        path = self.scenes / f"{file}.py"
        path.write_text(textwrap.dedent(source))
        return path

    def copy_scene(self, name: str) -> None:
        shutil.copy(ROOT / "scenes" / f"{name}.py", self.scenes / f"{name}.py")
        if (ROOT / "golden" / name).is_dir():
            shutil.copytree(ROOT / "golden" / name, self.golden / name)

    def args(self, *extra: str) -> list[str]:
        return [*extra, "--scenes", str(self.scenes), "--golden", str(self.golden)]

    def snapshot(self) -> dict[str, bytes]:
        """Every golden file's bytes, to prove nothing was touched."""
        return {
            str(p.relative_to(self.golden)): p.read_bytes()
            for p in sorted(self.golden.rglob("*"))
            if p.is_file()
        }


@pytest.fixture
def project(tmp_path: Path) -> Project:
    return Project(tmp_path)


def comparable(document: dict[str, Any]) -> dict[str, Any]:
    """A results document without what differs between two identical runs: the hash of
    each kept depth EXR file, whose header OpenImageIO stamps with the time of writing."""
    for scene in document.get("scenes", []):
        for record in [*scene.get("frames", []), *scene.get("checks", [])]:
            hashes = record.get("evidence", {}).get("actual_hashes")
            if hashes:
                hashes.pop("exr_sha256", None)
    return document

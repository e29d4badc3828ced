"""A real failing run for the report's tests: a scratch project whose scenes changed.

``tiny`` has goldens, then turns one frame by a degree and moves its pivot;
``contradiction`` has no golden and a ``differ`` check that cannot hold;
a script named with HTML metacharacters raises an error full of them.
The actual depth of each failing frame is kept beside its PNGs, as ``check``
keeps it (written here only if this harness's ``check`` does not yet).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from harness.cli import main
from harness.loader import load_scene
from harness.render import renderer
from tests.conftest import Project

HOSTILE = "<img src=x onerror=\"document.title='pwned'\"> & </script><b>bold</b>"
HOSTILE_FILE = "odd<i>&name"

CONTRADICTION = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, differ

SCENE = Scene(
    name="contradiction",
    size=(64, 64),
    frames=[Pose(name="a", rotation=AxisAngle(axis=(0, 1, 0), angle=30))],
    checks=[differ("a", "a:matrix")],  # the two paths agree, so this cannot hold
)
"""


def failing_run(root: Path) -> Project:
    """Make the project under ``root``, run ``check`` into ``root/out``; it must fail."""
    root.mkdir(parents=True, exist_ok=True)
    project = Project(root)
    project.write_scene("tiny", [0, 40, 90])
    assert main(["update", *project.args()]) == 0
    source = project.scenes / "tiny.py"
    source.write_text(
        source.read_text()
        .replace("angle=angle", "angle=angle + (1 if angle == 40 else 0)")
        .replace("pivot=(0.2, 0.0, 0.1)", "pivot=(0.2, 0.0, 0.1 if angle != 90 else 0.16)")
    )
    project.write_script("contradiction", CONTRADICTION)
    project.write_script(HOSTILE_FILE, f"raise RuntimeError({HOSTILE!r})\n")
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    keep_actual_depth(project, "tiny", ["a040", "a090"])
    return project


def keep_actual_depth(project: Project, scene_name: str, frames: list[str]) -> None:
    """``<out>/<scene>/<frame>.actual.depth.exr`` for each frame, rendered again if absent."""
    scene = load_scene(project.scenes / f"{scene_name}.py")
    width, height = scene.size
    for frame in scene.frames:
        path = project.out / scene_name / f"{frame.name}.actual.depth.exr"
        if frame.name not in frames or path.exists():
            continue
        pose = frame.poses()[frame.representations[0]]
        depth = renderer(width, height, "osmesa").render(pose, frame.pivot).depth
        spec = oiio.ImageSpec(width, height, 1, oiio.FLOAT)
        output = oiio.ImageOutput.create(str(path))
        assert output is not None and output.open(str(path), spec)
        assert output.write_image(np.ascontiguousarray(depth[..., None]))
        output.close()

"""A real failing run for the report's tests: a scratch project whose scenes changed.

``tiny`` has goldens, then turns one frame by a degree and moves its pivot;
``contradiction`` has no golden and a ``differ`` check that cannot hold;
a script named with HTML metacharacters raises an error full of them.
``check`` keeps each failing frame's actual depth beside its PNGs.
"""

from __future__ import annotations

from pathlib import Path

from harness.cli import main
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
    return project

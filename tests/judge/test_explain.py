"""harness.judge.explain: failures that say which inputs changed, which object moved, and
the turn that separates the render's pose from the golden's.

The scenarios are the issue's: an Euler angle changed from 10 to 10.5 and the
pivot moved, a pivot moved along the rotation axis (only the marker moves:
x ↦ R(x − r) + r is unchanged when r moves by δ with Rδ = δ), goldens
damaged with unchanged inputs, a regression the inputs do not show (the cube
turned at the renderer), and a sequence off by one.  Expected turns come from
scipy, not from the project's quaternion module.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from harness.cli import main
from harness.files.image_files import read_png, write_png
from harness.geometry.types import FloatArray, Vector
from harness.judge.explain import Explanation, InputChange, Moved, input_changes, moved_objects
from harness.render.image import RenderedImage
from harness.render.renderer import BACKGROUND, CUBE, MARKER, Labels, Size, shared_renderer
from harness.results.model import FrameResult, Status
from harness.run.runner import check_scene
from harness.scene.loader import load_suite
from harness.scene.tolerance import Tolerance
from harness.store.golden import GoldenStore
from tests.conftest import Project

EULER_SCENE = """
from harness.frames import Pose
from harness.rotations import Euler
from harness.scene import Scene

SCENE = Scene(
    name="turn",
    size=(96, 96),
    frames=[
        Pose(name="a", rotation=Euler(x={x}, y=30, z=0), pivot=(0.7, 0.0, {z})),
        Pose(name="b", rotation=Euler(x=0, y=0, z=40), pivot=(0.0, 0.0, 0.7)),
    ],
)
"""

# The pivot sits outside the cube, so its marker shows; it moves along the y axis.
AXIS_SCENE = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="marker",
    size=(96, 96),
    frames=[Pose(name="a", rotation=AxisAngle(axis=(0, 1, 0), angle=30), pivot=(0.8, {y}, 0.6))],
)
"""


# ------------------------------------------------------------------ inputs
def test_leaves_are_dotted_paths_with_xyz_for_three_vectors() -> None:
    recorded = {"kind": "pose", "euler_deg": {"x": 10, "y": 0, "order": "ZXY"}, "pivot": [0, 0, 0]}
    current = {
        "kind": "pose",
        "euler_deg": {"x": 10.5, "y": 0.0, "order": "ZXY"},
        "pivot": (0.0, 0.0, 0.03),
    }
    changes = input_changes(recorded, current)
    assert [c.text() for c in changes] == ["euler_deg.x 10 → 10.5", "pivot.z 0 → 0.03"]


def test_other_lists_are_indexed_and_one_sided_leaves_are_absent() -> None:
    changes = input_changes({"keys": [1, 2], "gone": "yes"}, {"keys": [1, 3], "new": 0.25})
    assert [c.text() for c in changes] == ["keys.1 2 → 3", "gone yes → absent", "new absent → 0.25"]


def test_numbers_compare_by_value_and_print_exactly() -> None:
    assert input_changes({"t": 1}, {"t": 1.0}) == []
    assert input_changes({"b": True}, {"b": 1}) == [InputChange(path="b", recorded=True, current=1)]
    (change,) = input_changes({"t": 0.1}, {"t": 0.1 + 1e-12})
    assert change.text() == f"t 0.1 → {0.1 + 1e-12!r}"


def test_explanation_text_says_unchanged_or_changed_and_what_moved() -> None:
    same = Explanation(inputs_recorded=True, moved=Moved.CUBE, cube_pixels=3)
    assert same.text() == (
        "inputs unchanged: the difference comes from the code or the renderer; "
        "moved: cube (pixels failing on colour, coverage or depth: 3 on the cube)"
    )
    changed = Explanation(
        inputs_recorded=True,
        inputs_changed=(InputChange(path="t", recorded=0.5, current=0.25),),
        provenance_changed=("cpu_model: 'A' -> 'B'",),
        moved=Moved.BOTH,
        cube_pixels=1,
        marker_pixels=2,
    )
    assert changed.text() == (
        "inputs changed: t 0.5 → 0.25; renderer differs: cpu_model: 'A' -> 'B'; "
        "moved: cube and pivot marker "
        "(pixels failing on colour, coverage or depth: 1 on the cube, 2 on the pivot marker)"
    )
    assert changed.to_dict()["text"] == changed.text()
    unknown = Explanation(inputs_recorded=False)
    assert unknown.text() == "inputs not recorded in the manifest; moved: neither object"


# ------------------------------------------------------------- what moved
def picture(covered: list[tuple[int, int]], value: int = 200) -> RenderedImage:
    color = np.zeros((8, 8, 3), np.uint8)
    depth = np.zeros((8, 8), np.float32)
    for row, column in covered:
        color[row, column] = value
        depth[row, column] = 5.0
    return RenderedImage(color=color, depth=depth)


def test_a_pixel_belongs_to_the_objects_either_image_shows_there() -> None:
    golden = picture([(1, 1), (5, 5)])
    actual = picture([(1, 1), (6, 6)])  # the object at (5, 5) moved to (6, 6)
    actual_labels = np.zeros((8, 8), np.uint8)
    actual_labels[1, 1], actual_labels[6, 6] = CUBE, MARKER
    golden_labels = np.zeros((8, 8), np.uint8)
    golden_labels[1, 1], golden_labels[5, 5] = CUBE, MARKER
    moved = moved_objects(actual, golden, Tolerance(), actual_labels, golden_labels)
    assert moved == (Moved.MARKER, 0, 2)


def test_without_the_goldens_labels_its_coverage_goes_to_the_nearest_actual_object() -> None:
    golden = picture([(1, 1), (5, 5)])
    actual = picture([(1, 1), (6, 6)])
    labels = np.full((8, 8), BACKGROUND, np.uint8)
    labels[1, 1], labels[6, 6] = CUBE, MARKER
    assert moved_objects(actual, golden, Tolerance(), labels, None) == (Moved.MARKER, 0, 2)


# ------------------------------------------------------- through the CLI
def failing_frame(
    project: Project, capsys: pytest.CaptureFixture[str]
) -> tuple[str, dict[str, Any]]:
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    out = capsys.readouterr().out
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("FAIL"))
    end = next((i for i in range(start + 1, len(lines)) if not lines[i].startswith(" ")), None)
    line = " ".join(text.strip() for text in lines[start:end])  # the headline and its details
    results = json.loads((project.out / "results.json").read_text())
    record = next(f for s in results["scenes"] for f in s["frames"] if f["status"] == "fail")
    return line, record


def test_a_changed_euler_angle_and_a_moved_pivot_are_named(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    scene = project.scenes / "turn.py"
    scene.write_text(EULER_SCENE.format(x=10, z=0))
    assert main(["update", *project.args()]) == 0
    scene.write_text(EULER_SCENE.format(x=10.5, z=0.03))
    capsys.readouterr()
    line, record = failing_frame(project, capsys)
    words = "inputs changed: euler_deg.x 10 → 10.5; pivot.z 0 → 0.03"
    assert words in line
    explanation = record["explanation"]
    assert explanation["text"] in line  # the same words in the line and in results.json
    assert explanation["inputs_changed"] == [
        {"path": "euler_deg.x", "recorded": 10, "current": 10.5},
        {"path": "pivot.z", "recorded": 0.0, "current": 0.03},
    ]
    assert explanation["moved"] == "cube and pivot marker"
    assert explanation["cube_pixels"] > 0
    assert explanation["marker_pixels"] > 0


def test_a_pivot_moved_along_the_axis_moves_only_the_marker(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    scene = project.scenes / "marker.py"
    scene.write_text(AXIS_SCENE.format(y=0.3))
    assert main(["update", *project.args()]) == 0
    scene.write_text(AXIS_SCENE.format(y=0.38))
    capsys.readouterr()
    line, record = failing_frame(project, capsys)
    assert "inputs changed: pivot.y 0.3 → 0.38" in line
    assert "moved: pivot marker (" in line
    assert record["explanation"]["moved"] == "pivot marker"
    assert record["explanation"]["cube_pixels"] == 0


def test_unchanged_inputs_blame_the_code_or_the_renderer(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    scene = project.scenes / "turn.py"
    scene.write_text(EULER_SCENE.format(x=10, z=0))
    assert main(["update", *project.args()]) == 0
    manifest_path = project.golden / "turn" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    manifest["provenance"]["gl_renderer"] = "Some Other Renderer"
    manifest_path.write_text(json.dumps(manifest))
    golden = project.golden / "turn" / "a.png"
    color = read_png(golden)
    color[40:44, 40:44] = 255 - color[40:44, 40:44]  # what another renderer might draw
    write_png(golden, color)
    capsys.readouterr()
    line, record = failing_frame(project, capsys)
    assert "inputs unchanged: the difference comes from the code or the renderer" in line
    assert "renderer differs: gl_renderer: 'Some Other Renderer' ->" in line
    assert record["explanation"]["inputs_changed"] == []
    assert record["explanation"]["provenance_changed"][0].startswith("gl_renderer:")


def test_a_passing_frame_is_never_segmented(
    capsys: pytest.CaptureFixture[str], project: Project, monkeypatch: pytest.MonkeyPatch
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0

    def forbidden(*args: object) -> None:
        raise AssertionError("segmented on the passing path")

    monkeypatch.setattr("harness.render.render_process.RenderProcess.segment", forbidden)
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    capsys.readouterr()


# ------------------------------------------------------- told as a rotation
SEQUENCE = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="seq",
    size=(128, 128),
    frames=[
        Pose(name=f"f{{i}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=angle),
             pivot=(0.2, 0.0, 0.1))
        for i, angle in enumerate({angles})
    ],
)
"""


class Turning:
    """The real renderer with a regression the inputs do not show: every render's cube
    turned ``turn_deg`` about ``axis`` through its centre (a conversion gone wrong)."""

    def __init__(self, axis: tuple[float, float, float], turn_deg: float) -> None:
        self.real = shared_renderer("osmesa")
        self.backend, self.provenance = self.real.backend, self.real.provenance
        unit = np.asarray(axis) / np.linalg.norm(axis)
        self.nudge = Rotation.from_rotvec(unit * math.radians(turn_deg)).as_matrix()

    def turned(self, transform: FloatArray) -> FloatArray:
        moved = np.array(transform, dtype=float)
        moved[:3, :3] = self.nudge @ moved[:3, :3]
        return moved

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        return self.real.render(self.turned(transform), pivot, size)

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        return self.real.segment(self.turned(transform), pivot, size)


def regressed(project: Project, renderer: Turning) -> list[FrameResult]:
    """The sequence's goldens made right, then checked with ``renderer``: its failures."""
    project.write_script("seq", SEQUENCE.format(angles=[0, 15, 30, 45]))
    assert main(["update", *project.args()]) == 0
    loaded = load_suite(project.scenes).scenes[0]
    result = check_scene(loaded.scene, loaded.script, GoldenStore(project.golden), renderer, None)
    return [f for f in result.frames if f.status == Status.FAIL]


def test_a_regression_the_inputs_do_not_show_is_told_as_the_turn_it_makes(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    axis = (0.3, -0.8, 0.52)
    failures = regressed(project, Turning(axis, 0.5))
    assert [f.frame for f in failures] == ["f0", "f1", "f2", "f3"]
    unit = np.asarray(axis) / np.linalg.norm(axis)
    for failure in failures:
        assert failure.explanation is not None
        pose = failure.explanation.pose
        assert pose is not None, failure.frame
        assert pose.angle_deg == pytest.approx(0.5, abs=1e-3)
        assert pose.axis is not None
        assert math.degrees(math.acos(min(1.0, float(np.dot(pose.axis, unit))))) < 0.2
        assert pose.centre_offset is not None  # turned about its centre: it did not move
        assert math.hypot(*pose.centre_offset) <= 1e-4 + pose.offset_bound
        assert pose.matches_frame == ""
        text = failure.explanation.text()
        assert text.startswith(
            "inputs unchanged: the pose differs, so the difference comes from the code; "
            "the render shows the cube turned 0.50° about (0.30, −0.80, 0.52) from the "
            "golden's pose, its centre unmoved (within 0.0001); moved: cube"
        ), text
        assert text in failure.line()  # the pytest line says it too


def test_a_turn_too_small_for_an_axis_says_so(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    failures = regressed(project, Turning((1.0, 0.0, 0.0), 0.005))
    assert failures  # 0.005° fails the tolerance on some frame
    for failure in failures:
        assert failure.explanation is not None
        pose = failure.explanation.pose
        assert pose is not None
        assert pose.axis is None
        assert pose.angle_deg == pytest.approx(0.005, abs=5e-4)
        assert "turned 0.005° about an axis that cannot be told," in failure.explanation.text()


def test_a_sequence_off_by_one_names_the_golden_whose_pose_it_shows(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    scene = project.write_script("seq", SEQUENCE.format(angles=[0, 15, 30, 45]))
    assert main(["update", *project.args()]) == 0
    scene.write_text(SEQUENCE.format(angles=[0, 15, 45, 45]))  # f2 renders f3's angle
    capsys.readouterr()
    line, record = failing_frame(project, capsys)
    pose = record["explanation"]["pose"]
    assert pose["matches_frame"] == "seq/f3"
    assert pose["angle_deg"] == pytest.approx(15.0, abs=1e-3)
    assert pose["same_pose"] is False
    axis = np.array([1, 2, 0.5]) / np.linalg.norm([1, 2, 0.5])
    np.testing.assert_allclose(pose["axis"], axis, atol=1e-4)
    # the cube turns about the pivot r: its centre goes from r − R₃₀·r to r − R₄₅·r
    pivot = np.array([0.2, 0.0, 0.1])
    r30, r45 = (Rotation.from_rotvec(axis * math.radians(a)) for a in (30, 45))
    moved = r30.apply(pivot) - r45.apply(pivot)  # within what two-face views allow
    assert np.linalg.norm(pose["centre_offset"] - moved) <= pose["offset_bound"] + 1e-5
    assert "inputs changed: axis_angle.angle_deg 30 → 45; the render shows the cube turned " in line
    assert "it shows the pose of seq/f3's golden" in line
    assert record["explanation"]["text"] in line

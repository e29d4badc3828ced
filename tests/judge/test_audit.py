"""harness.judge.audit: every frame in view, big enough, and able to catch a small error."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from harness.cli import main
from harness.frames import Interpolated, Pose
from harness.geometry import matrices
from harness.geometry.types import FloatArray, Vector
from harness.judge.audit import (
    MARGIN_PX,
    MIN_COVERAGE,
    FrameAudit,
    audit_frame,
    perturbations,
    scene_warnings,
)
from harness.judge.pose import AGREEMENT
from harness.render.renderer import render_frames, shared_renderer
from harness.rotations import AxisAngle, Euler
from harness.scene import Scene, agree
from harness.scene.loader import Suite
from harness.scene.tolerance import Tolerance
from harness.store.golden import GoldenStore
from tests.conftest import Project
from tests.fakes import FakeRenderer

POSE = AGREEMENT["osmesa"]

# Turning 180° about an axis perpendicular to the pivot p carries the cube's centre to 2p.
FAR_LEFT = (-1.4, 0.9, 0.0)  # 2p is out at the left edge of the view
BEHIND = (-2.28, -1.74, -3.12)  # 2p = -1.2 × the camera's eye: far behind the origin, small


def test_identity_cannot_see_a_moved_pivot_and_a_turn_about_z_not_one_along_z() -> None:
    identity = perturbations(np.eye(4), (0.1, 0.2, 0.3))
    assert {k for k, v in identity.items() if isinstance(v, str)} == {
        "pivot_x",
        "pivot_y",
        "pivot_z",
    }
    assert all("identity" in str(identity[k]) for k in ("pivot_x", "pivot_y", "pivot_z"))
    about_z = matrices.rotation_about(
        matrices.matrix_from_axis_angle((0, 0, 1), 30, degrees=True), (0.1, 0.2, 0.3)
    )
    blind = {k: v for k, v in perturbations(about_z, (0.1, 0.2, 0.3)).items() if isinstance(v, str)}
    assert list(blind) == ["pivot_z"]
    assert "rotation axis" in blind["pivot_z"]


def test_a_shift_moves_the_cube_by_i_minus_r_delta() -> None:
    pivot = (0.2, -0.1, 0.3)
    rotation = matrices.matrix_from_axis_angle((1, 2, 0.5), 40, degrees=True)
    transform = matrices.rotation_about(rotation, pivot)
    shifted = perturbations(transform, pivot)["pivot_x"]
    assert not isinstance(shifted, str)
    rebuilt = matrices.rotation_about(rotation, np.add(pivot, (0.005, 0, 0)))
    np.testing.assert_allclose(shifted, rebuilt, atol=1e-15)


def pose_scene(
    name: str,
    pivot: Vector,
    angle: float = 180.0,
    *,
    tolerance: Tolerance | None = None,
    exempt: dict[str, str] | None = None,
) -> Scene:
    """One frame turned ``angle`` about an axis perpendicular to the pivot."""
    x, y, z = np.cross(pivot, (0.0, 0.0, 1.0))
    return Scene(
        name=name,
        size=(96, 96),
        frames=[Pose(name="f", rotation=AxisAngle(axis=(x, y, z), angle=angle), pivot=pivot)],
        tolerance=tolerance or Tolerance(),
        exempt=exempt or {},
    )


def audit_of(scene: Scene) -> FrameAudit:
    renderer = shared_renderer("osmesa")
    rendered = next(render_frames(scene, renderer))
    primary = rendered.frame.representations[0]
    return audit_frame(
        scene, rendered.frame, rendered.transforms[primary], rendered.images[primary], renderer
    )


def test_a_frame_leaving_the_view_is_clipped() -> None:
    audit = audit_of(pose_scene("orbit", FAR_LEFT))
    assert audit.margin_px < MARGIN_PX
    assert audit.refused
    assert "clipped" in audit.refusal()
    assert audit.near_edges == ("top", "left")  # 2p lies up and left, out of the view


@pytest.mark.parametrize(
    ("margin", "edges", "said"),
    [
        (0, ("left",), "the cube touches the left edge of the image"),
        (1, ("bottom", "right"), "the cube comes within 1px of the bottom and right edges"),
        (0, (), "the cube touches an edge of the image"),
    ],
)
def test_a_clipped_frame_says_which_edge(margin: int, edges: tuple[str, ...], said: str) -> None:
    audit = FrameAudit(
        scene="s", frame="f", coverage=0.1, margin_px=margin, sensitivity=(), near_edges=edges
    )
    (problem,) = audit.problems
    assert problem.startswith(f"clipped: {said}")
    assert problem.endswith(f"(it must stay {MARGIN_PX}px inside every edge)")


def test_the_manifest_records_the_agreement_exemption_beside_the_audit() -> None:
    audit = FrameAudit(
        scene="s", frame="f", coverage=0.1, margin_px=9, sensitivity=(), agreement_exempt="why"
    )
    assert audit.to_manifest() == {
        "coverage": 0.1,
        "margin_px": 9,
        "insensitive": {},
        "agreement_exempt": "why",
    }
    assert (
        "agreement_exempt"
        not in FrameAudit(
            scene="s", frame="f", coverage=0.1, margin_px=9, sensitivity=()
        ).to_manifest()
    )  # a frame without one records what it always did: goldens do not change


def test_a_far_away_cube_is_too_small() -> None:
    audit = audit_of(pose_scene("far", BEHIND))
    assert audit.coverage < MIN_COVERAGE
    assert audit.margin_px >= MARGIN_PX
    assert any("too small" in p for p in audit.problems)


def test_a_tolerance_that_passes_everything_is_insensitive() -> None:
    loose = Tolerance(max_differing_pixels=10**6, max_depth_error=10.0)
    audit = audit_of(pose_scene("loose", (0.1, 0.2, 0.0), 40, tolerance=loose))
    assert audit.problems == (
        "insensitive to turn_x, turn_y, turn_z, pivot_x, pivot_y, pivot_z "
        "(its own tolerance passes them)",
    )


@pytest.mark.slow
def test_every_committed_frame_is_trusted(suite: Suite, store: GoldenStore) -> None:
    """Each scene's manifest records the audit of every frame it holds, as ``update`` ran it."""
    for loaded in suite.scenes:
        scene = loaded.scene
        manifest = store.manifest(scene.name)
        assert manifest is not None, scene.name
        for frame in scene.frames:
            audit = manifest.frames[frame.name].audit
            assert audit, f"{scene.name}/{frame.name} was never audited"
            trusted = audit["margin_px"] >= MARGIN_PX and audit["coverage"] >= MIN_COVERAGE
            assert trusted or frame.name in scene.exempt, f"{scene.name}/{frame.name}"


def test_the_marker_on_the_border_is_not_the_cube_clipped() -> None:
    """The audit measures the cube alone (the renderer's segmentation), not the marker."""
    renderer = shared_renderer("osmesa")
    pivot = (2.73, -1.26, 0.0)  # the marker touches the right edge of a 96×96 view
    scene = Scene(
        name="marked",
        size=(96, 96),
        frames=[Pose(name="f", rotation=AxisAngle(axis=(0, 0, 1), angle=0), pivot=pivot)],
    )
    drawn = renderer.render(np.eye(4), pivot, scene.size).depth > 0
    assert drawn[:, -1].any()  # drawn pixels do reach the border
    audit = audit_of(scene)
    assert audit.margin_px >= MARGIN_PX
    assert audit.problems == ()


# ------------------------------------------------------------------------- the pose
def test_a_frame_shows_the_pose_its_transform_describes() -> None:
    audit = audit_of(pose_scene("posed", (0.1, 0.2, 0.0), 40))
    assert audit.pose is not None
    assert audit.pose.agrees
    found = audit.pose.agreement
    assert found.rotation_read == "rotation"  # two faces or more at 96²
    assert found.angle_deg is not None
    assert found.angle_deg < POSE.rotation_deg
    assert found.centre_error is not None
    assert found.centre_error < POSE.centre
    assert audit.problems == ()
    assert "pose" not in audit.to_manifest()  # its figures churn: never recorded


def test_a_renderer_that_does_not_draw_the_stage_is_not_read() -> None:
    scene = pose_scene("fake", (0.1, 0.2, 0.0), 40)
    rendered = next(render_frames(scene, FakeRenderer()))
    primary = rendered.frame.representations[0]
    audit = audit_frame(
        scene, rendered.frame, rendered.transforms[primary], rendered.images[primary],
        FakeRenderer(),
    )  # fmt: skip
    assert audit.pose is None


def transposed(place: Callable[..., None]) -> Callable[..., None]:
    """The stage placing the cube by the inverse of its rotation."""

    def wrong(stage: Any, transform: FloatArray, pivot: Vector) -> None:
        matrix = np.array(transform, dtype=float)
        matrix[:3, :3] = matrix[:3, :3].T
        place(stage, matrix, pivot)

    return wrong


def mirrored(place: Callable[..., None]) -> Callable[..., None]:
    """The stage placing the cube's centre at minus its translation."""

    def wrong(stage: Any, transform: FloatArray, pivot: Vector) -> None:
        matrix = np.array(transform, dtype=float)
        matrix[:3, 3] = -matrix[:3, 3]
        place(stage, matrix, pivot)

    return wrong


AXIS, PIVOT = (1.0, 2.0, 0.5), (0.3, 0.1, 0.2)
PAIR = f"""
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="pair",
    size=(96, 96),
    frames=[Pose(name=f"a{{angle}}", rotation=AxisAngle(axis={AXIS}, angle=angle),
                 pivot={PIVOT}) for angle in (40, 70)],
)
"""


def turned_twice(angle: float) -> str:
    """R and Rᵀ are 2θ apart."""
    return f"rotation off by {2 * angle:.4f}°"


def centre_twice(angle: float) -> str:
    """The centre r − R·r and its mirror are twice its length apart (R by scipy)."""
    pivot = np.array(PIVOT)
    axis = np.array(AXIS) / np.linalg.norm(AXIS)
    centre = pivot - Rotation.from_rotvec(axis * np.radians(angle)).apply(pivot)
    return f"centre off by {2 * np.linalg.norm(centre):.2g} (allowed 0.0001)"


@pytest.mark.parametrize(
    ("error", "off"),
    [(transposed, turned_twice), (mirrored, centre_twice)],
    ids=["rotation transposed", "translation mirrored"],
)
def test_a_convention_error_both_math_paths_share_is_refused(
    capsys: pytest.CaptureFixture[str],
    project: Project,
    monkeypatch: pytest.MonkeyPatch,
    error: Callable[[Callable[..., None]], Callable[..., None]],
    off: Callable[[float], str],
) -> None:
    """The error is made in the stage, which every representation goes through: they all
    agree, every check holds, and only the pose read back from the pixels tells."""
    from harness.render import render_process
    from harness.render.renderer import shared_renderer
    from harness.render.stage import Stage

    project.write_script("pair", PAIR)
    monkeypatch.setattr(Stage, "place", error(Stage.place))
    # The stage is patched in this process: update renders here, not in a child.
    monkeypatch.setattr(render_process, "render_process", shared_renderer)
    assert main(["update", *project.args()]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert [line for line in lines if line.startswith("FAIL")] == [
        "FAIL    pair/a40",
        "FAIL    pair/a70",
    ]
    refusals = [lines[lines.index(f"FAIL    pair/{frame}") + 1] for frame in ("a40", "a70")]
    for refusal, (frame, angle) in zip(refusals, (("a40", 40), ("a70", 70)), strict=True):
        assert refusal.startswith("        audit: pose: the render shows the cube turned ")
        assert ", its transform describes the cube turned " in refusal  # both poses named
        assert off(angle) in refusal
        assert refusal.endswith(
            f"a convention error the math paths share?; fix the scene or exempt {frame!r} "
            "with a reason"
        )
    assert not (project.golden / "pair").exists()
    assert main(["audit", *project.args()]) == 1
    out = capsys.readouterr().out
    assert out.count("REFUSED pair/a") == 2


def test_audit_prints_each_scenes_worst_agreement(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script("pair", PAIR)
    assert main(["audit", *project.args()]) == 0
    out = capsys.readouterr().out
    (line,) = [line for line in out.splitlines() if line.startswith("POSE")]
    assert line.startswith("POSE    pair: read back within ")
    assert "of the poses the transforms describe (allowed 0.001° and 0.0001); 2 frames show" in line
    assert out.splitlines()[-1].endswith(
        "and show the pose its transform describes (the POSE lines)"
    )


# ------------------------------------------------------------------ update refuses, exempt
ORBIT = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="orbit",
    size=(96, 96),
    frames=[
        Pose(name="near", rotation=AxisAngle(axis=(1, 2, 0.5), angle=40), pivot=(0.1, 0.2, 0.0)),
        Pose(name="gone", rotation=AxisAngle(axis=(0.9, 1.4, 0), angle=180), pivot={far}),
    ],{exempt}
)
"""


def test_update_refuses_a_clipped_frame_naming_it(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script("orbit", ORBIT.format(far=FAR_LEFT, exempt=""))
    assert main(["update", *project.args()]) == 1
    out = capsys.readouterr().out
    assert "FAIL    orbit/gone\n        audit: clipped" in out
    assert "exempt 'gone' with a reason" in out
    assert "goldens not written" in out
    assert not (project.golden / "orbit").exists()


def test_an_exempt_frame_is_written_and_recorded(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    reason = '\n    exempt={"gone": "shows the cube leaving the view on purpose"},'
    project.write_script("orbit", ORBIT.format(far=FAR_LEFT, exempt=reason))
    assert main(["update", *project.args()]) == 0, capsys.readouterr().out
    manifest = json.loads((project.golden / "orbit" / "manifest.json").read_text())
    gone = manifest["frames"]["gone"]["audit"]
    assert gone["exempt"] == "shows the cube leaving the view on purpose"
    assert any("clipped" in p for p in gone["problems"])
    assert "exempt" not in manifest["frames"]["near"]["audit"]
    capsys.readouterr()
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    results = json.loads((project.out / "results.json").read_text())
    assert results["scenes"][0]["exempt"] == {"gone": "shows the cube leaving the view on purpose"}
    main(["list", "--frames", *project.args()])
    assert "exempt: shows the cube leaving the view on purpose" in capsys.readouterr().out
    assert main(["audit", "--scenes", str(project.scenes)]) == 0
    assert "EXEMPT  orbit/gone  clipped" in capsys.readouterr().out


def test_audit_command_exits_1_on_a_frame_update_would_refuse(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script("orbit", ORBIT.format(far=BEHIND, exempt=""))
    assert main(["audit", "--scenes", str(project.scenes)]) == 1
    out = capsys.readouterr().out
    assert "REFUSED orbit/gone  audit: too small" in out
    assert "1 frame trusted, 0 exempt, 1 refused" in out


def test_list_frames_shows_what_each_frame_cannot_see(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40])
    assert main(["update", *project.args()]) == 0
    capsys.readouterr()
    main(["list", "--frames", *project.args()])
    out = capsys.readouterr().out
    assert out.count("insensitive to pivot_") == 3  # a000 is the identity
    assert "insensitive to pivot_x: (I - R) delta = 0: the rotation is the identity" in out


# ---------------------------------------------------------------------------- warnings
def test_angles_that_look_like_radians_warn() -> None:
    scene = Scene(
        name="rad",
        frames=[
            Pose(name="a", rotation=AxisAngle(axis=(0, 0, 1), angle=1.5708)),
            Pose(name="b", rotation=Euler(x=0.5, y=0, z=3)),
        ],
    )
    assert any("were these radians?" in w for w in scene_warnings(scene))
    degrees = Scene(name="deg", frames=[Pose(name="a", rotation=Euler(x=0.5, y=90, z=3))])
    assert scene_warnings(degrees) == []


def test_identical_frames_no_check_relates_warn() -> None:
    frames = [
        Pose(name="a", rotation=AxisAngle(axis=(0, 0, 1), angle=30)),
        Pose(name="b", rotation=AxisAngle(axis=(0, 0, 2), angle=30)),
        Pose(name="c", rotation=AxisAngle(axis=(0, 0, 1), angle=30), pivot=(0.1, 0, 0)),
    ]
    (warning,) = scene_warnings(Scene(name="twins", frames=frames))
    assert warning.startswith("frames a, b have identical transforms and pivots")
    related = Scene(name="twins", frames=frames, checks=[agree("a", "b")])
    assert scene_warnings(related) == []


def test_an_interpolation_going_nowhere_warns() -> None:
    still = AxisAngle(axis=(1, 0, 0), angle=30)
    scene = Scene(name="still", frames=[Interpolated(name="t", start=still, end=still, t=0.5)])
    assert scene_warnings(scene) == ["t: the interpolation's start and end are the same"]


def test_the_project_scenes_raise_no_warnings(suite: Suite) -> None:
    assert {s.scene.name: scene_warnings(s.scene) for s in suite.scenes} == {
        s.scene.name: [] for s in suite.scenes
    }


def test_update_prints_the_warnings(capsys: pytest.CaptureFixture[str], project: Project) -> None:
    project.write_script(
        "rad",
        """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene

        SCENE = Scene(name="rad", size=(96, 96), frames=[
            Pose(name="a", rotation=AxisAngle(axis=(1, 2, 0.5), angle=0.7)),
            Pose(name="b", rotation=AxisAngle(axis=(1, 2, 0.5), angle=1.4)),
        ])
        """,
    )
    main(["update", *project.args()])
    assert "NOTE    rad: warning: every angle is within ±2π" in capsys.readouterr().out


# ----------------------------------------------------------------------- a new scene
NEW_SCENE = '''"""A new scene, written as the README says."""

from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="tumble",
    frames=[
        Pose(name=f"deg{a:03d}", rotation=AxisAngle(axis=(-1, 0.5, 2), angle=a),
             pivot=(0.3, 0.3, -0.2))
        for a in range(20, 360, 40)
    ],
)
'''


@pytest.mark.slow
def test_a_new_scene_updates_and_passes_the_suites_own_tests(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    """A new scene, written as the README says: ``update`` writes it, ``check`` passes it,
    and the tests that hold every committed scene (they take a suite and its goldens, not a
    list of names) hold it as well."""
    from harness.scene.loader import load_suite
    from harness.store.golden import GoldenStore
    from tests.run import test_runner

    (project.scenes / "tumble.py").write_text(NEW_SCENE)
    assert main(["update", *project.args()]) == 0
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    capsys.readouterr()
    suite, store = load_suite(project.scenes), GoldenStore(project.golden)
    assert suite.names == ["tumble"]
    test_runner.test_a_tenth_of_a_degree_fails_every_frame_with_and_without_cross_cpu_noise(
        suite, store
    )
    test_runner.test_a_pivot_moved_by_five_thousandths_fails_every_turned_frame(suite, store)
    test_every_committed_frame_is_trusted(suite, store)
    test_the_project_scenes_raise_no_warnings(suite)

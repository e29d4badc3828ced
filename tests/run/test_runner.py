"""harness.run.runner: the judging path of ``harness check``, against perturbed renders,
and the check and update logic against a fake renderer.

The perturbations are the regressions the harness exists to catch: every
frame's pose turned by 0.1° about several axes, and its pivot moved by 0.005
units, must fail against the committed golden.  The second half runs the
runner with :class:`tests.fakes.FakeRenderer`, without OpenGL.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest

from harness.cli import main
from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.geometry import matrices
from harness.geometry.types import FloatArray, Vector
from harness.judge.audit import perturbations
from harness.judge.compare import rejections
from harness.render.image import RenderedImage
from harness.render.provenance import Provenance
from harness.render.renderer import Labels, RenderedFrame, Size, render_frames, shared_renderer
from harness.results.model import RunResult, SceneResult, Status, summary_lines
from harness.run.runner import check_scene, judge_frame, run_check, run_update
from harness.scene import Scene
from harness.scene.loader import LoadedScene, Suite, load_suite
from harness.store.golden import GoldenStore, UpdateOutcome
from tests.conftest import ROOT, Project
from tests.fakes import FAKE_PROVENANCE, FakeRenderer

AXES = {
    "x": (1.0, 0.0, 0.0),
    "y": (0.0, 1.0, 0.0),
    "z": (0.0, 0.0, 1.0),
    "oblique": (0.3, -0.8, 0.5),
}


def scene_named(suite: Suite, name: str) -> LoadedScene:
    loaded = suite.get(name)
    assert loaded is not None, f"no scene {name!r} in scenes/"
    return loaded


def judged(loaded: LoadedScene, store: GoldenStore, frame_name: str, pose: np.ndarray) -> Status:
    """Render ``pose`` as the frame's primary image and judge it exactly as ``check`` does."""
    scene = loaded.scene
    frame = scene.frame(frame_name)
    image = shared_renderer("osmesa").render(pose, frame.pivot, scene.size)
    rendered = RenderedFrame(frame=frame, images={frame.representations[0]: image})
    return judge_frame(scene, rendered, store, store.manifest(scene.name), None).status


def fresh_python(code: str) -> subprocess.CompletedProcess[str]:
    """``code`` run by a fresh interpreter on this checkout: what it imports is its own."""
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False, cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip


def all_frames(suite: Suite) -> list[tuple[str, str]]:
    return [(s.scene.name, f.name) for s in suite.scenes for f in s.scene.frames]


def test_re_render_passes_on_the_fast_path(suite: Suite, store: GoldenStore) -> None:
    loaded = scene_named(suite, "spin")
    result = check_scene(loaded.scene, loaded.script, store, shared_renderer("osmesa"), None)
    assert all(f.status == Status.PASS and f.fast_path for f in result.frames)
    assert all(c.status == Status.PASS and c.identical for c in result.checks)


@pytest.mark.slow
def test_a_pivot_moved_by_five_thousandths_fails_every_turned_frame(
    suite: Suite, store: GoldenStore
) -> None:
    """x ↦ R(x − r) + r moves by (I − R)·δ when r moves by δ: nothing to see when that is 0.

    Which shifts cannot be seen is the audit's call (:func:`harness.judge.audit.perturbations`),
    and the committed manifests record the same; every other shift, along the three axes
    and two random directions, fails.
    """
    rng = np.random.default_rng(0)
    escaped, blind = [], 0
    for scene_name, frame_name in all_frames(suite):
        loaded = scene_named(suite, scene_name)
        frame = loaded.scene.frame(frame_name)
        pose = frame.transforms()[frame.representations[0]]
        shifts = {k: v for k, v in perturbations(pose, frame.pivot).items() if "pivot" in k}
        invisible = {k: v for k, v in shifts.items() if isinstance(v, str)}
        manifest = store.manifest(scene_name)
        assert manifest is not None
        assert manifest.frames[frame_name].audit["insensitive"] == invisible
        blind += len(invisible)
        moves = [v for v in shifts.values() if not isinstance(v, str)]
        if not invisible:  # two random directions as well
            for _ in range(2):
                delta = rng.normal(size=3)
                moved = np.asarray(frame.pivot) + 0.005 * delta / np.linalg.norm(delta)
                moves.append(matrices.rotation_about(pose[:3, :3], moved))
        for move in moves:
            if judged(loaded, store, frame_name, move) != Status.FAIL:
                escaped.append(f"{scene_name}/{frame_name}")
    assert escaped == []
    assert blind < 3 * len(all_frames(suite))  # most frames can see most shifts


def test_gimbal_lock_frames_render_identically_and_families_differ(
    suite: Suite, store: GoldenStore
) -> None:
    loaded = scene_named(suite, "gimbal_lock")
    result = check_scene(loaded.scene, loaded.script, store, shared_renderer("osmesa"), None)
    across = [c for c in result.checks if c.first.frame != c.second.frame]
    agreeing = [c for c in across if c.expect == "agree"]
    assert len(agreeing) == 6
    assert all(c.identical and c.status == Status.PASS for c in agreeing)
    differing = [c for c in across if c.expect == "differ"]
    assert differing
    assert all(c.status == Status.PASS and not c.identical for c in differing)


def test_gimbal_lock_euler_triple_differs_but_renders_the_same(suite: Suite) -> None:
    frame = scene_named(suite, "gimbal_lock").scene.frame("up30_shift_p35")
    q = frame.rotation.quaternion()  # type: ignore[union-attr]
    x, y, z = q.to_euler()
    assert (float(x), float(z)) == pytest.approx((90.0, 0.0))
    assert float(y) == pytest.approx(30.0)  # y − z of the declared (65, 35)
    probe = Scene(name="probe", frames=[frame])
    images = next(render_frames(probe, shared_renderer("osmesa"))).images
    assert images["euler"].same_pixels(images["quaternion"])


def test_double_cover_renders_q_and_minus_q_identically(suite: Suite, store: GoldenStore) -> None:
    loaded = scene_named(suite, "double_cover")
    result = check_scene(loaded.scene, loaded.script, store, shared_renderer("osmesa"), None)
    minus = [c for c in result.checks if c.second.representation == "minus_q"]
    assert len(minus) == len(loaded.scene.frames)
    assert all(c.identical for c in minus)


def test_slerp_report_shows_the_lerps_drifting_mid_way(suite: Suite, store: GoldenStore) -> None:
    loaded = scene_named(suite, "slerp")
    result = check_scene(loaded.scene, loaded.script, store, shared_renderer("osmesa"), None)
    measured = [c for c in result.checks if c.status == Status.MEASURED]
    assert {c.second.representation for c in measured} == {"nlerp", "matrix_lerp", "basis_slerp"}
    assert all(c.metrics is not None for c in measured)
    assert max(c.metrics.differing_pixels for c in measured if c.metrics) > 100
    required = [c for c in result.checks if c.expect == "agree"]
    assert required
    assert all(c.status == Status.PASS for c in required)
    gaps = {
        (c.first.frame, c.second.representation): c.rotation_gap_deg
        for c in result.checks
        if c.rotation_gap_deg is not None
    }
    assert len(gaps) == len(result.checks)  # every pair rendered, so every gap is known
    assert all(gaps[(f"t{k:02d}of8", "matrix_slerp")] < 1e-9 for k in range(9))
    for k in (1, 2, 3):  # nlerp lags, then leads, by the same angle: symmetric about t = ½
        assert gaps[(f"t{k:02d}of8", "nlerp")] > 1.0
        assert gaps[(f"t{k:02d}of8", "nlerp")] == pytest.approx(gaps[(f"t{8 - k:02d}of8", "nlerp")])


# ------------------------------------------------ the runner's logic, without OpenGL
FAKE_SCENE = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, agree, differ

SCENE = Scene(
    name="{name}",
    size=(32, 32),
    frames=[
        Pose(name=f"a{{angle:03d}}", rotation=AxisAngle(axis={axis}, angle=angle))
        for angle in {angles}
    ],
    checks={checks},
)
"""


def write_fake_scene(
    project: Project,
    name: str,
    angles: list[int],
    *,
    axis: tuple[float, float, float] = (1.0, 2.0, 0.5),
    checks: str = "None",
) -> None:
    source = FAKE_SCENE.format(name=name, angles=angles, axis=axis, checks=checks)
    (project.scenes / f"{name}.py").write_text(source, encoding="utf-8")


def test_update_then_check_round_trips(project: Project) -> None:
    write_fake_scene(project, "one", [0, 40, 90])
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    made = run_update(load_suite(project.scenes), [], store, renderer)
    assert [f.update for f in made.scenes[0].frames] == [UpdateOutcome.ADDED] * 3
    manifest = store.manifest("one")
    assert manifest is not None
    assert manifest.provenance == FAKE_PROVENANCE.renderer()  # nothing of the machine
    checked = run_check(load_suite(project.scenes), [], store, renderer, None)
    assert checked.exit_code == EXIT_OK
    assert all(f.status == Status.PASS and f.fast_path for f in checked.scenes[0].frames)
    assert all(c.status == Status.PASS for c in checked.scenes[0].checks)
    before = project.snapshot()
    again = run_update(load_suite(project.scenes), [], store, renderer)
    assert [f.update for f in again.scenes[0].frames] == [UpdateOutcome.UNCHANGED] * 3
    assert project.snapshot() == before  # nothing rewritten, not even the manifest


def test_check_fails_a_frame_whose_render_moved_and_passes_the_rest(project: Project) -> None:
    write_fake_scene(project, "one", [0, 40, 90])
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    run_update(load_suite(project.scenes), [], store, renderer)
    write_fake_scene(project, "one", [0, 40, 90], axis=(0.0, 1.0, 0.0))  # a040, a090 turn
    result = run_check(load_suite(project.scenes), [], store, renderer, None)
    statuses = [f.status for f in result.scenes[0].frames]
    assert statuses == [Status.PASS, Status.FAIL, Status.FAIL]  # a000 is the identity still
    assert result.exit_code == EXIT_FAILED


def test_update_refuses_a_new_scene_whose_check_fails(project: Project) -> None:
    write_fake_scene(project, "one", [0, 40], checks='[differ("a040", "a040:matrix")]')
    result = run_update(load_suite(project.scenes), [], GoldenStore(project.golden), FakeRenderer())
    (scene,) = result.scenes
    assert scene.written is False
    assert scene.notes == (
        "goldens not written: every frame must render, pass the audit, and every check must hold",
    )
    differs = [c for c in scene.checks if c.expect == "differ"]
    assert [c.status for c in differs] == [Status.FAIL]
    assert all(c.status == Status.PASS for c in scene.checks if c not in differs)
    assert not (project.golden / "one").exists()
    assert result.exit_code == EXIT_FAILED


def test_update_refuses_to_overwrite_goldens_when_a_check_fails(project: Project) -> None:
    write_fake_scene(project, "one", [0, 40])
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    run_update(load_suite(project.scenes), [], store, renderer)
    before = project.snapshot()
    write_fake_scene(project, "one", [0, 50], checks='[agree("a000", "a050")]')
    result = run_update(load_suite(project.scenes), [], store, renderer)
    assert result.scenes[0].written is False
    assert project.snapshot() == before  # a040 kept, a050 not added, nothing staged left behind


def test_errors_of_one_frame_do_not_stop_the_others(project: Project) -> None:
    project.write_script(
        "one",
        """
        from harness.frames import Pose
        from harness.rotations import AxisAngle, Euler
        from harness.scene import Scene

        SCENE = Scene(name="one", size=(32, 32), frames=[
            Pose(name="before", rotation=AxisAngle(axis=(0, 1, 0), angle=20)),
            Pose(name="zero", rotation=AxisAngle(axis=(0, 0, 0), angle=20)),
            Pose(name="nan", rotation=Euler(x=float("nan"), y=0, z=0)),
            Pose(name="after", rotation=AxisAngle(axis=(0, 1, 0), angle=60)),
        ])
        """,
    )
    renderer = FakeRenderer()
    store = GoldenStore(project.golden)
    updated = run_update(load_suite(project.scenes), [], store, renderer)
    frames = updated.scenes[0].frames
    assert [f.status for f in frames] == [Status.PASS, Status.ERROR, Status.ERROR, Status.PASS]
    assert (
        frames[1].message == "one/zero: axis: axis must have non-zero length, got [0.0, 0.0, 0.0]"
    )
    assert frames[2].message.startswith("one/nan: ")
    audited = sum(  # the audit's perturbed renders of the good frames (update only)
        not isinstance(moved, str)
        for frame in load_suite(project.scenes).scenes[0].scene.frames[::3]
        for moved in perturbations(frame.transforms()["quaternion"], frame.pivot).values()
    )
    assert renderer.renders == 2 * 4 + audited  # both good frames, every representation
    assert updated.scenes[0].written is False
    checked = run_check(load_suite(project.scenes), [], store, renderer, None)
    statuses = [f.status for f in checked.scenes[0].frames]
    assert statuses == [Status.MISSING, Status.ERROR, Status.ERROR, Status.MISSING]
    checks = {c.first.frame: c.status for c in checked.scenes[0].checks}
    assert checks == {
        "before": Status.PASS,
        "zero": Status.ERROR,
        "nan": Status.ERROR,
        "after": Status.PASS,
    }


def test_a_script_that_does_not_load_is_an_error_beside_the_scenes_that_do(
    project: Project,
) -> None:
    write_fake_scene(project, "one", [0])
    project.write_script("two", "raise RuntimeError('no')\n")
    renderer = FakeRenderer()
    result = run_check(load_suite(project.scenes), [], GoldenStore(project.golden), renderer, None)
    assert [(s.scene, bool(s.error)) for s in result.scenes] == [("two", True), ("one", False)]
    assert result.provenance == FAKE_PROVENANCE
    only_broken = run_check(
        load_suite(project.scenes), ["two"], GoldenStore(project.golden), renderer, None
    )
    assert only_broken.provenance is None  # nothing rendered, nothing to say where from


def test_runner_logic_imports_no_opengl(project: Project) -> None:
    """The runner, the check book and the fake renderer run a check without OpenGL."""
    write_fake_scene(project, "one", [0, 40])
    code = f"""
import sys
from pathlib import Path
import tests.run.test_checkbook, tests.results.test_model
from harness.store.golden import GoldenStore
from harness.scene.loader import load_suite
from harness.run.runner import run_check, run_update
from tests.fakes import FakeRenderer
suite, store = load_suite(Path({str(project.scenes)!r})), GoldenStore(Path({str(project.golden)!r}))
assert run_update(suite, [], store, FakeRenderer()).exit_code == 0
assert run_check(suite, [], store, FakeRenderer(), None).exit_code == 0
print(sorted(m for m in ("OpenGL", "pyrender", "trimesh") if m in sys.modules))
"""
    done = fresh_python(code)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "[]\n"


class Flickering:
    """The real renderer, with the colour of the renders numbered in ``off`` (from 1) halved."""

    def __init__(self, off: Callable[[int], bool]) -> None:
        self.real = shared_renderer("osmesa")
        self.backend, self.calls, self.off = self.real.backend, 0, off

    @property
    def provenance(self) -> Provenance:
        return self.real.provenance

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        return self.real.segment(transform, pivot, size)

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        image = self.real.render(transform, pivot, size)
        self.calls += 1
        if not self.off(self.calls):
            return image
        return RenderedImage(color=np.ascontiguousarray(image.color // 2), depth=image.depth)


def tiny_check(project: Project, renderer: Flickering) -> SceneResult:
    project.write_scene("tiny", [40])  # renders 1-4: its representations, primary first
    assert main(["update", *project.args()]) == 0
    loaded = load_suite(project.scenes).scenes[0]
    return check_scene(loaded.scene, loaded.script, GoldenStore(project.golden), renderer, None)


def test_a_frame_whose_two_renders_differ_is_flaky_not_failed(project: Project) -> None:
    result = tiny_check(project, Flickering(off=lambda call: call == 1))  # the re-render is 5th
    frame = result.frames[0]
    assert frame.status == Status.FLAKY
    assert "two renders differ: the renderer is not deterministic" in frame.message
    run = RunResult(command="check", scenes=(result,), provenance=None)
    assert run.exit_code == 1
    assert run.counts()["frames"]["flaky"] == 1
    assert "0 failed, 1 flaky" in summary_lines(run)[0]


def test_a_regression_that_renders_the_same_twice_is_a_failure(project: Project) -> None:
    result = tiny_check(project, Flickering(off=lambda call: True))
    assert result.frames[0].status == Status.FAIL


def test_a_frame_that_passes_is_rendered_once(project: Project) -> None:
    renderer = Flickering(off=lambda call: False)
    assert tiny_check(project, renderer).frames[0].status == Status.PASS
    assert renderer.calls == 4


def noisy(image: RenderedImage, rng: np.random.Generator) -> RenderedImage:
    """llvmpipe on another CPU: shading off by up to ±2 levels, depth by ±1e-6, at random."""
    hit = rng.random(image.depth.shape) < 0.5
    shade = rng.integers(-2, 3, image.color.shape) * hit[..., None]
    color = np.clip(image.color.astype(np.int16) + shade, 0, 255).astype(np.uint8)
    wobble = rng.uniform(-1e-6, 1e-6, image.depth.shape) * hit * (image.depth > 0)
    return RenderedImage(color=color, depth=(image.depth + wobble).astype(np.float32))


@pytest.mark.slow
def test_a_tenth_of_a_degree_fails_every_frame_with_and_without_cross_cpu_noise(
    suite: Suite, store: GoldenStore
) -> None:
    """Every frame turned by 0.1° about each of :data:`AXES` fails as ``check`` judges it;
    with noise, every frame passes and every 0.1° turn about x, y and z still fails.

    The noisy images are judged by the verdict rule (:func:`rejections`: ``check``'s
    verdict without the SSIM that noise over the whole image makes slow), and every 8th
    noisy frame through ``check``'s own path as well.  Each turned frame renders once.
    """
    rng = np.random.default_rng(8)
    renderer = shared_renderer("osmesa")
    wrong = []
    for index, (scene_name, frame_name) in enumerate(all_frames(suite)):
        loaded = scene_named(suite, scene_name)
        scene = loaded.scene
        frame = scene.frame(frame_name)
        primary = frame.representations[0]
        pose = frame.transforms()[primary]
        image = noisy(renderer.render(pose, frame.pivot, scene.size), rng)
        golden, tolerance = store.load(scene_name, frame_name, scene.size), scene.tolerance
        if rejections(image, golden, tolerance):
            wrong.append(f"{scene_name}/{frame_name}: fails with noise")
        if index % 8 == 0:
            rendered = RenderedFrame(frame=frame, images={primary: image})
            judged_noisy = judge_frame(scene, rendered, store, store.manifest(scene_name), None)
            if judged_noisy.status != Status.PASS:
                wrong.append(f"{scene_name}/{frame_name}: {judged_noisy.status} in check")
        for axis_name, axis in AXES.items():
            turn = matrices.matrix_from_axis_angle(axis, 0.1, degrees=True)
            turned = renderer.render(
                matrices.rotation_about(turn, frame.pivot) @ pose, frame.pivot, scene.size
            )
            rendered = RenderedFrame(frame=frame, images={primary: turned})
            verdict = judge_frame(scene, rendered, store, store.manifest(scene_name), None)
            if verdict.status != Status.FAIL:
                wrong.append(f"{scene_name}/{frame_name}: 0.1° about {axis_name} {verdict.status}")
            with_noise = axis_name == "oblique" or rejections(noisy(turned, rng), golden, tolerance)
            if not with_noise:
                wrong.append(f"{scene_name}/{frame_name}: 0.1° about {axis_name} passes with noise")
    assert wrong == []


# ----------------------------------------------------- what the results record of a scene
def test_a_scenes_agreement_exemptions_reach_its_results(project: Project) -> None:
    source = FAKE_SCENE.format(name="one", angles=[0, 40], axis=(1.0, 2.0, 0.5), checks="None")
    source = source.replace(
        "    checks=None,", '    checks=None,\n    agreement_exempt={"a040": "why"},'
    )
    (project.scenes / "one.py").write_text(source, encoding="utf-8")
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    updated = run_update(load_suite(project.scenes), [], store, renderer)
    assert updated.scenes[0].agreement_exempt == {"a040": "why"}
    checked = run_check(load_suite(project.scenes), [], store, renderer, None)
    assert checked.scenes[0].agreement_exempt == {"a040": "why"}
    assert checked.scenes[0].to_dict()["agreement_exempt"] == {"a040": "why"}


LFS_POINTER = (
    "version https://git-lfs.github.com/spec/v1\n"
    "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    "size 1234\n"
)


@pytest.mark.parametrize("damaged", ["a040.png", "a040.depth.exr"])
def test_a_golden_that_is_a_git_lfs_pointer_gets_no_regenerate_hint(
    project: Project, damaged: str
) -> None:
    """``update`` would write a new image over the pointer, and with it the LFS object:
    the message says to fetch it, and nothing else."""
    write_fake_scene(project, "one", [0, 40])
    store, renderer = GoldenStore(project.golden), FakeRenderer()
    run_update(load_suite(project.scenes), [], store, renderer)
    (project.golden / "one" / damaged).write_text(LFS_POINTER)
    result = run_check(load_suite(project.scenes), [], store, renderer, None, verify=True)
    frame = result.scenes[0].frames[1]
    assert frame.status == Status.ERROR
    assert frame.message.endswith(
        "is a Git LFS pointer, not an image: fetch it with `git lfs pull`"
    )
    assert "regenerate" not in frame.message
    (project.golden / "one" / damaged).write_text("not an image at all\n")
    other = run_check(load_suite(project.scenes), [], store, renderer, None, verify=True)
    assert "; regenerate with: harness update one/a040" in other.scenes[0].frames[1].message


def test_a_passing_check_reads_no_pose(project: Project) -> None:
    """Only a failing frame pays for its pose: a passing check never imports the module."""
    project.write_scene("tiny", [0, 40])
    assert main(["update", *project.args()]) == 0
    code = f"""
import sys
from harness.cli import main
status = main(["check", "--scenes", {str(project.scenes)!r}, "--golden", {str(project.golden)!r},
               "--out", {str(project.out)!r}])
print(status, "harness.judge.pose" in sys.modules)
"""
    done = fresh_python(code)
    assert done.stdout.splitlines()[-1] == "0 False", done.stdout + done.stderr

"""harness.runner: the judging path of ``harness check``, against perturbed renders.

The perturbations are the regressions the harness exists to catch: every
frame's pose turned by 0.1° about several axes, and its pivot moved by 0.005
units, must fail against the committed golden.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness import matrices
from harness.checkbook import CheckBook
from harness.golden import GoldenStore
from harness.loader import LoadedScene, Suite
from harness.render import RenderedFrame, render_frames, shared_renderer
from harness.results import Status
from harness.runner import check_scene, judge_frame
from harness.scene import Scene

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


def all_frames(suite: Suite) -> list[tuple[str, str]]:
    return [(s.scene.name, f.name) for s in suite.scenes for f in s.scene.frames]


def test_re_render_passes_on_the_fast_path(suite: Suite, store: GoldenStore) -> None:
    loaded = scene_named(suite, "spin")
    result = check_scene(loaded.scene, loaded.script, store, shared_renderer("osmesa"), None)
    assert all(f.status == Status.PASS and f.fast_path for f in result.frames)
    assert all(c.status == Status.PASS and c.identical for c in result.checks)


def test_a_tenth_of_a_degree_fails_every_frame(suite: Suite, store: GoldenStore) -> None:
    escaped = []
    for scene_name, frame_name in all_frames(suite):
        loaded = scene_named(suite, scene_name)
        frame = loaded.scene.frame(frame_name)
        pose = frame.transforms()[frame.representations[0]]
        for axis_name, axis in AXES.items():
            error = matrices.rotation_about(
                matrices.matrix_from_axis_angle(axis, 0.1, degrees=True), frame.pivot
            )
            if judged(loaded, store, frame_name, error @ pose) != Status.FAIL:
                escaped.append(f"{scene_name}/{frame_name} about {axis_name}")
    assert escaped == []


def test_a_pivot_moved_by_five_thousandths_fails_every_turned_frame(
    suite: Suite, store: GoldenStore
) -> None:
    """x ↦ R(x − r) + r moves by (I − R)·δ when r moves by δ: nothing to see when R = I."""
    rng = np.random.default_rng(0)
    escaped, identities = [], 0
    for scene_name, frame_name in all_frames(suite):
        loaded = scene_named(suite, scene_name)
        frame = loaded.scene.frame(frame_name)
        pose = frame.transforms()[frame.representations[0]]
        if np.allclose(pose[:3, :3], np.eye(3), atol=1e-12):
            identities += 1
            continue
        for _ in range(2):
            delta = rng.normal(size=3)
            moved = np.asarray(frame.pivot) + 0.005 * delta / np.linalg.norm(delta)
            if (
                judged(loaded, store, frame_name, matrices.rotation_about(pose[:3, :3], moved))
                != Status.FAIL
            ):
                escaped.append(f"{scene_name}/{frame_name}")
    assert escaped == []
    assert identities == 6  # z, x, y and xyz at 0° in euler_sweep; spin at 0° twice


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


def test_images_are_released_as_soon_as_no_check_needs_them(suite: Suite) -> None:
    scene = scene_named(suite, "gimbal_lock").scene  # has checks across frames
    book = CheckBook(scene, None)
    held = []
    for rendered in render_frames(scene, shared_renderer("osmesa")):
        book.add(rendered)
        held.append(len(book.images))
    assert book.due == {}
    assert book.images == {}
    assert book.transforms == {}
    assert max(held) <= 3  # the first frame of each family waits for its siblings

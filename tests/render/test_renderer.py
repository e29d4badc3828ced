"""render.renderer, harness.render.stage and harness.render.provenance: real OSMesa renders."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Iterable, Iterator

import numpy as np
import pytest

from harness.errors import RendererUnavailable
from harness.frames import Pose
from harness.geometry import matrices
from harness.geometry.types import FloatArray
from harness.judge.compare import compare
from harness.render.backend import select_backend
from harness.render.image import RenderedImage
from harness.render.renderer import (
    BACKGROUND,
    CUBE,
    MARKER,
    PyrenderRenderer,
    RenderRequest,
    render_frames,
    shared_renderer,
)
from harness.render.stage import FACE_COLORS
from harness.rotations import AxisAngle, Euler
from harness.scene import Scene
from harness.scene.loader import Suite
from harness.scene.tolerance import Tolerance
from harness.store.golden import GoldenStore
from tests.fakes import FakeRenderer

PIVOT = (0.2, -0.1, 0.1)


SIZE = (256, 256)


@pytest.fixture(scope="module")
def gl() -> PyrenderRenderer:
    return shared_renderer("osmesa")


def pose(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    return matrices.rotation_about(
        matrices.matrix_from_axis_angle(axis, angle, degrees=True), PIVOT
    )


def test_render_returns_colour_and_depth(gl: PyrenderRenderer) -> None:
    image = gl.render(pose((1, 1, 0), 30), PIVOT, SIZE)
    assert image.color.shape == (256, 256, 3)
    assert image.color.dtype == np.uint8
    assert image.depth.shape == (256, 256)
    assert image.depth.dtype == np.float32
    covered = image.depth > 0
    assert 0.02 < covered.mean() < 0.5  # a cube, not an empty or full frame
    assert np.all(image.color[~covered] == 0)  # black background


def test_one_renderer_per_process_and_backend_renders_every_size(gl: PyrenderRenderer) -> None:
    assert shared_renderer("osmesa") is gl
    small = gl.render(pose((1, 1, 0), 30), PIVOT, (64, 48))
    assert small.color.shape == (48, 64, 3)
    assert small.depth.shape == (48, 64)
    again = gl.render(pose((1, 1, 0), 30), PIVOT, SIZE)
    assert again.same_pixels(gl.render(pose((1, 1, 0), 30), PIVOT, SIZE))


def test_re_renders_are_bit_exact(gl: PyrenderRenderer) -> None:
    first = gl.render(pose((1, 2, 3), 50), PIVOT, SIZE)
    gl.render(pose((0, 1, 0), 10), PIVOT, SIZE)
    again = gl.render(pose((1, 2, 3), 50), PIVOT, SIZE)
    assert first.same_pixels(again)


def test_the_six_faces_have_distinct_colours() -> None:
    assert len(set(FACE_COLORS.values())) == 6


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1)])
@pytest.mark.parametrize("turn", [90, 180, 270])
def test_a_symmetry_of_the_bare_cube_is_caught(
    gl: PyrenderRenderer, axis: tuple[float, float, float], turn: float
) -> None:
    """Turning about a face axis by a multiple of 90° maps the cube's shape onto itself;
    only the face colours tell the two apart."""
    centred = matrices.matrix_from_axis_angle((1, 2, 0.5), 35, degrees=True)
    base = matrices.rotation_about(centred, (0, 0, 0))
    turned = matrices.rotation_about(
        centred @ matrices.matrix_from_axis_angle(axis, turn, degrees=True), (0, 0, 0)
    )
    a, b = gl.render(base, (0, 0, 0), SIZE), gl.render(turned, (0, 0, 0), SIZE)
    np.testing.assert_allclose(a.depth, b.depth, atol=1e-4)  # same shape on screen
    assert not compare(b, a, Tolerance()).passed


def test_every_golden_frame_fits_inside_the_image(suite: Suite, store: GoldenStore) -> None:
    for loaded in suite.scenes:
        for frame in loaded.scene.frames:
            depth = store.load(loaded.scene.name, frame.name, loaded.scene.size).depth
            border = np.concatenate([depth[0], depth[-1], depth[:, 0], depth[:, -1]])
            assert np.all(border == 0), f"{loaded.scene.name}/{frame.name} touches the edge"


def test_provenance_describes_the_machine(gl: PyrenderRenderer) -> None:
    provenance = gl.provenance
    assert provenance.backend == "osmesa"
    assert "llvmpipe" in provenance.gl_renderer or provenance.gl_renderer
    assert provenance.mesa_version
    assert provenance.mesa_version in provenance.gl_version
    assert provenance.pyrender == "0.1.45"
    assert provenance.pyopengl.startswith("3.1.")
    assert provenance.cpu_vendor
    assert provenance.numpy


def test_backend_cannot_change_once_opengl_is_loaded(gl: PyrenderRenderer) -> None:
    with pytest.raises(RendererUnavailable, match="needs a new process"):
        select_backend("egl")
    with pytest.raises(RendererUnavailable, match="not supported"):
        select_backend("vulkan")


EGL_PROBE = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    from harness.scene.loader import load_scene
    from harness.store.golden import GoldenStore
    from harness.judge.compare import compute_metrics
    from harness.scene.tolerance import Tolerance
    from harness.render.renderer import render_frames, shared_renderer
    scene = load_scene(Path("scenes/spin.py"))
    store = GoldenStore(Path("golden"))
    worst = 0.0
    for rendered in render_frames(scene, shared_renderer("egl")):
        golden = store.load(scene.name, rendered.frame.name, scene.size)
        image = rendered.images["quaternion"]
        worst = max(worst, compute_metrics(image, golden, Tolerance()).differing_fraction)
    print(worst)
    """
)


@pytest.mark.slow
def test_egl_backend_differs_from_osmesa_goldens_only_along_edges() -> None:
    """Mesa's software EGL renders with 4× MSAA; OSMesa does not.  Run in a fresh
    process: the backend is fixed when OpenGL is first imported."""
    probe = subprocess.run(
        [sys.executable, "-c", "import os; os.environ['PYOPENGL_PLATFORM']='egl'; "
         "import pyrender; pyrender.OffscreenRenderer(8, 8)"],
        capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip
    if probe.returncode != 0:
        pytest.skip(f"no EGL on this machine: {probe.stderr.strip().splitlines()[-1:]}")
    result = subprocess.run(
        [sys.executable, "-c", EGL_PROBE], capture_output=True, text=True, check=True, timeout=300
    )
    worst = float(result.stdout.strip())
    assert 0.0 < worst < 0.02, worst  # edges only: about 0.4% of a frame


def test_segmentation_labels_exactly_what_the_render_covers(gl: PyrenderRenderer) -> None:
    """The marker sits on the pivot, outside the cube here, so both objects show."""
    pivot = (0.8, 0.3, 0.6)
    transform = matrices.rotation_about(
        matrices.matrix_from_axis_angle((0, 1, 0), 30, degrees=True), pivot
    )
    before = gl.render(transform, pivot, SIZE)
    labels = gl.segment(transform, pivot, SIZE)
    assert labels.shape == (256, 256)
    assert labels.dtype == np.uint8
    assert set(np.unique(labels)) == {BACKGROUND, CUBE, MARKER}
    np.testing.assert_array_equal(labels > 0, before.depth > 0)
    # the marker is white and lit; the cube's faces are saturated colours
    marker = before.color[labels == MARKER].astype(int)
    assert np.all(marker.max(axis=-1) - marker.min(axis=-1) < 10)
    cube = before.color[labels == CUBE].astype(int)
    assert np.all(cube.max(axis=-1) - cube.min(axis=-1) > 40)
    assert gl.render(transform, pivot, SIZE).same_pixels(before)  # rendering is unaffected


class FarAhead(FakeRenderer):
    """The fake renderer, handed the renders as one stream, which it draws to the end
    before it gives back a single image (as far ahead as a renderer can be)."""

    def __init__(self) -> None:
        super().__init__()
        self.streams = 0

    def render_each(self, requests: Iterable[RenderRequest]) -> Iterator[RenderedImage]:
        self.streams += 1
        drawn = list(requests)
        return iter([self.render(r.transform, r.pivot, r.size) for r in drawn])


def test_a_renderer_that_renders_ahead_is_handed_the_scene_s_renders_in_order(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    scene = Scene(
        name="one",
        size=(32, 24),
        frames=[
            Pose(name="before", rotation=AxisAngle(axis=(0, 1, 0), angle=20)),
            Pose(name="zero", rotation=AxisAngle(axis=(0, 0, 0), angle=20)),
            Pose(name="nan", rotation=Euler(x=float("nan"), y=0, z=0)),
            Pose(name="after", rotation=AxisAngle(axis=(1, 1, 0), angle=60), pivot=(0.1, 0, 0)),
        ],
    )
    one_at_a_time = list(render_frames(scene, FakeRenderer()))
    worked_out: list[str] = []
    transforms = Pose.transforms

    def counted(frame: Pose) -> dict[str, FloatArray]:
        worked_out.append(frame.name)
        return transforms(frame)

    monkeypatch.setattr(Pose, "transforms", counted)
    ahead = FarAhead()
    streamed = list(render_frames(scene, ahead))
    assert ahead.streams == 1
    assert worked_out == ["before", "zero", "nan", "after"]  # once each
    assert [f.error for f in streamed] == [f.error for f in one_at_a_time]
    assert [f.error != "" for f in streamed] == [False, True, True, False]
    for got, expected in zip(streamed, one_at_a_time, strict=True):
        assert list(got.images) == list(expected.images)
        for name, image in got.images.items():
            assert image.same_pixels(expected.images[name]), (got.frame.name, name)
            assert np.array_equal(got.transforms[name], expected.transforms[name])
    assert not np.array_equal(
        streamed[0].images["quaternion"].color, streamed[3].images["quaternion"].color
    )

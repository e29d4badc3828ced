"""harness.render.readback: colour and depth read back bit for bit as pyrender reads them."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from harness.geometry import matrices
from harness.render.readback import linear_depth, read_back_directly
from harness.render.renderer import PyrenderRenderer, shared_renderer
from tests.conftest import ROOT


def pyrender_linear_depth(window: np.ndarray, z_near: float, z_far: float | None) -> np.ndarray:
    """pyrender 0.1.45's ``Renderer.read_depth_buf`` after its ``glReadPixels``, verbatim."""
    depth_im = np.flip(window, axis=0)
    inf_inds = depth_im == 1.0
    depth_im = 2.0 * depth_im - 1.0
    noninf = np.logical_not(inf_inds)
    if z_far is None:
        depth_im[noninf] = 2 * z_near / (1.0 - depth_im[noninf])
    else:
        depth_im[noninf] = (2.0 * z_near * z_far) / (
            z_far + z_near - depth_im[noninf] * (z_far - z_near)
        )
    depth_im[inf_inds] = 0.0
    return depth_im


def windows() -> Iterator[np.ndarray]:
    rng = np.random.default_rng(17)
    yield np.ones((6, 9), np.float32)  # nothing drawn
    yield rng.uniform(0.0, 0.999, (7, 5)).astype(np.float32)  # drawn everywhere
    for _ in range(6):  # a blob somewhere, with holes, and a stray pixel
        window = np.ones((40, 50), np.float32)
        top, left = rng.integers(0, 30), rng.integers(0, 40)
        window[top : top + 10, left : left + 10] = rng.uniform(0.2, 0.99, (10, 10))
        window[rng.random((40, 50)) < 0.02] = 1.0
        window[rng.integers(0, 40), rng.integers(0, 50)] = np.float32(rng.uniform(0, 1))
        yield window


@pytest.mark.parametrize("planes", [(2.0, 20.0), (0.05, 100.0), (2.0, None)])
def test_linear_depth_is_pyrenders_bit_for_bit(planes: tuple[float, float | None]) -> None:
    for window in windows():
        expected = pyrender_linear_depth(window, *planes)
        got = linear_depth(window, *planes)
        assert got.dtype == np.float32
        assert got.flags.c_contiguous
        assert got.tobytes() == np.ascontiguousarray(expected).tobytes()


def test_the_background_computed_in_the_box_raises_no_warning_pyrender_would_not() -> None:
    """With f/n beyond 2²⁴, (f + n) − (f − n) rounds to 0 in float32: d = 1 divides by 0
    in the box, and is zeroed; pyrender never computes it."""
    window = np.array([[0.5, 1.0, 0.5]], np.float32)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        expected = pyrender_linear_depth(window, 1e-3, 1e6)
        got = linear_depth(window, 1e-3, 1e6)
    assert got.tobytes() == expected.tobytes()


def test_a_render_reads_the_depth_pyrender_reads(gl: PyrenderRenderer) -> None:
    """The default framebuffer (OSMesa): ours against pyrender's own method, on the same
    frames, from nothing drawn to a frame the cube fills."""
    coverage = []
    for size in ((256, 256), (61, 97)):
        for transform, pivot in placements():
            fast = renders(gl, size, transform, pivot)
            slow = pyrender_s_own_readback(gl, size, transform, pivot)
            assert fast[1].tobytes() == slow[1].tobytes()
            assert fast[0].tobytes() == slow[0].tobytes()
            assert not fast[0].flags.writeable  # as pyrender's colour: what is hashed stays
            color, depth = read_into(gl, size, transform, pivot)
            assert depth.tobytes() == slow[1].tobytes()
            assert color.tobytes() == slow[0].tobytes()
            coverage.append(float((fast[1] > 0).mean()))
    assert min(coverage) == 0.0
    assert max(coverage) == 1.0
    assert any(0.0 < c < 0.01 for c in coverage)  # the marker alone


@pytest.mark.slow
def test_egl_framebuffers_read_the_depth_pyrender_reads() -> None:
    """pyrender's own framebuffers (EGL's path), in a fresh process: the backend is fixed
    when OpenGL is first imported."""
    probe = subprocess.run(
        [sys.executable, "-c", "import os; os.environ['PYOPENGL_PLATFORM']='egl'; "
         "import pyrender; pyrender.OffscreenRenderer(8, 8)"],
        capture_output=True, text=True, check=False, timeout=120, cwd=ROOT,
    )  # fmt: skip
    if probe.returncode != 0:
        pytest.skip(f"no EGL on this machine: {probe.stderr.strip().splitlines()[-1:]}")
    script = textwrap.dedent(
        """
        import os
        os.environ["PYOPENGL_PLATFORM"] = "egl"
        from harness.render.renderer import shared_renderer
        from tests.render.test_readback import (
            placements, pyrender_s_own_readback, read_into, renders
        )
        gl = shared_renderer("egl")
        for transform, pivot in placements():
            fast = renders(gl, (128, 96), transform, pivot)
            slow = pyrender_s_own_readback(gl, (128, 96), transform, pivot)
            assert fast[1].tobytes() == slow[1].tobytes()
            assert fast[0].tobytes() == slow[0].tobytes()
            color, depth = read_into(gl, (128, 96), transform, pivot)
            assert (color.tobytes(), depth.tobytes()) == (slow[0].tobytes(), slow[1].tobytes())
        print("same")
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert done.stdout.strip() == "same", done.stderr


# ---------------------------------------------------------------- helpers (also run under EGL)
@pytest.fixture(scope="module")
def gl() -> PyrenderRenderer:
    return shared_renderer("osmesa")


def placements() -> list[tuple[np.ndarray, tuple[float, float, float]]]:
    """A turned cube; the cube beyond the far plane (the marker alone); nothing at all;
    the cube grown to fill the frame."""
    pivot = (0.2, -0.1, 0.1)
    axis_angle = matrices.matrix_from_axis_angle((1, 2, 3), 50, degrees=True)
    away = matrices.translation((0.0, 40.0, 0.0))
    return [
        (matrices.rotation_about(axis_angle, pivot), pivot),
        (away, pivot),
        (away, (0.0, 40.0, 0.0)),
        (np.diag([6.0, 6.0, 6.0, 1.0]), pivot),
    ]


def renders(gl: PyrenderRenderer, size: tuple[int, int], transform: Any, pivot: Any) -> Any:
    target = gl._target(size)
    target.stage.place(transform, pivot)
    return target.offscreen.render(target.stage.scene)


def read_into(
    gl: PyrenderRenderer, size: tuple[int, int], transform: Any, pivot: Any
) -> tuple[np.ndarray, np.ndarray]:
    """The same frame read straight into arrays of the caller's, filled with garbage
    first (so every byte must be written): colour top row first, and depth."""
    width, height = size
    rows = np.full((height, width, 3), 0xAB, np.uint8)
    depth = np.full((height, width), np.nan, np.float32)
    gl.render_into(transform, pivot, size, rows, depth)
    return np.flip(rows, axis=0), depth


def test_reading_into_arrays_of_the_wrong_shape_is_refused(gl: PyrenderRenderer) -> None:
    transform, pivot = placements()[0]
    rows = np.zeros((32, 32, 3), np.uint8)
    with pytest.raises(ValueError, match="cannot read 48×32 colour into"):
        gl.render_into(transform, pivot, (48, 32), rows, np.zeros((32, 48), np.float32))
    with pytest.raises(ValueError, match="cannot write"):
        linear_depth(np.ones((4, 5), np.float32), 1.0, 9.0, out=np.zeros((5, 4), np.float32))


def test_linear_depth_into_an_array_is_the_same_bit_for_bit() -> None:
    for window in windows():
        out = np.full(window.shape, np.nan, np.float32)
        assert linear_depth(window, 2.0, 20.0, out=out) is out
        assert out.tobytes() == linear_depth(window, 2.0, 20.0).tobytes()


def pyrender_s_own_readback(
    gl: PyrenderRenderer, size: tuple[int, int], transform: Any, pivot: Any
) -> Any:
    """The same frame read back by pyrender's own methods."""
    offscreen = gl._target(size).offscreen
    renderer = offscreen._renderer
    del renderer.read_depth_buf, renderer.read_color_buf, renderer._read_main_framebuffer
    try:
        return renders(gl, size, transform, pivot)
    finally:
        read_back_directly(offscreen)

"""Colour and depth read back from pyrender's context: pyrender's bytes, in fewer passes.

:func:`read_back_directly` makes one pyrender ``OffscreenRenderer`` read back this way,
on OSMesa's default framebuffer and EGL's framebuffers alike; :func:`reading_into` reads
a render straight into a caller's arrays (the render process's shared memory), and
:func:`linear_depth` gives pyrender's distances bit for bit.  Each method is restated
from pyrender 0.1.45 (pinned exactly; ``tests/render/test_readback.py`` compares them).
"""

from __future__ import annotations

import sys
import types
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["linear_depth", "read_back_directly", "reading_into"]


def linear_depth(
    window: NDArray[np.float32],
    z_near: float,
    z_far: float | None,
    out: NDArray[np.float32] | None = None,
) -> NDArray[np.float32]:
    """pyrender's distances of ``window`` depths (``(H, W) float32``, rows as the buffer
    holds them, bottom first), top row first: in ``out`` if given (C-ordered, of the
    window's shape), else in a new C-ordered array."""
    window = np.flip(window, axis=0)
    drawn = window != 1.0
    if out is None:
        depth = np.zeros(window.shape, dtype=np.float32)
    elif out.shape != window.shape or not out.flags.c_contiguous:
        raise ValueError(f"cannot write {window.shape} distances into {out.shape}")
    else:
        depth = out
        depth[...] = 0.0
    rows = np.flatnonzero(drawn.any(axis=1))
    if rows.size == 0:
        return depth
    top, bottom = int(rows[0]), int(rows[-1]) + 1
    columns = np.flatnonzero(drawn[top:bottom].any(axis=0))
    box = np.s_[top:bottom, int(columns[0]) : int(columns[-1]) + 1]
    part = 2.0 * window[box] - 1.0  # pyrender's first step
    # The background inside the box is computed too (and zeroed below): its d = 1
    # divides by 0 without a far plane, or with f/n beyond float32's 2²⁴.
    with np.errstate(divide="ignore"):
        if z_far is None:
            np.subtract(1.0, part, out=part)
            np.divide(2 * z_near, part, out=part)
        else:
            part *= z_far - z_near
            np.subtract(z_far + z_near, part, out=part)
            np.divide(2.0 * z_near * z_far, part, out=part)
    np.putmask(part, ~drawn[box], 0.0)
    depth[box] = part
    return depth


_INTO = "_harness_read_into"  # on pyrender's Renderer: (colour, depth) to read into


@contextmanager
def reading_into(
    offscreen: Any, color: NDArray[np.uint8], depth: NDArray[np.float32]
) -> Iterator[None]:
    """While in effect, an RGB render of ``offscreen`` (made to :func:`read_back_directly`)
    reads its colour into ``color`` (``(H, W, 3) uint8``, rows bottom first, as OpenGL
    holds them) and its distances into ``depth`` (``(H, W) float32``, top row first),
    both C-ordered, and hands back views of them: no array of its own to copy from."""
    renderer = offscreen._renderer
    setattr(renderer, _INTO, (color, depth))
    try:
        yield
    finally:
        setattr(renderer, _INTO, None)


def read_back_directly(offscreen: Any) -> None:
    """Make pyrender's ``offscreen`` renderer read back as this module does.

    The methods are set on its ``Renderer`` instance, which pyrender makes
    again if the viewport of an OSMesa ``OffscreenRenderer`` is resized; the
    harness never resizes one (a context per size), and a new instance would
    read back pyrender's way, the same bytes, only slower.
    """
    renderer = offscreen._renderer
    renderer.read_depth_buf = types.MethodType(_read_depth_buf, renderer)
    renderer.read_color_buf = types.MethodType(_read_color_buf, renderer)
    renderer._read_main_framebuffer = types.MethodType(_read_main_framebuffer, renderer)


def _read_depth_buf(self: Any) -> NDArray[np.float32]:
    """pyrender's ``Renderer.read_depth_buf``: the default framebuffer's depth."""
    from OpenGL import GL

    width, height = self.viewport_width, self.viewport_height
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
    GL.glReadBuffer(GL.GL_FRONT)
    window = _read_pixels(width, height, GL.GL_DEPTH_COMPONENT, 1)
    depth = linear_depth(window, self._latest_znear, self._latest_zfar, _into(self, 1))
    if sys.platform == "darwin":
        depth = self._resize_image(depth)
    return depth


def _read_main_framebuffer(self: Any, scene: Any, flags: Any) -> Any:
    """pyrender's ``Renderer._read_main_framebuffer``: its multisampled framebuffer
    resolved, then depth (and colour, unless ``DEPTH_ONLY``) read back."""
    from OpenGL import GL
    from pyrender.constants import RenderFlags

    width, height = self._main_fb_dims[0], self._main_fb_dims[1]
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
    GL.glBlitFramebuffer(
        0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR
    )
    GL.glBlitFramebuffer(
        0, 0, width, height, 0, 0, width, height, GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST
    )
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
    window = _read_pixels(width, height, GL.GL_DEPTH_COMPONENT, 1)
    camera = scene.main_camera_node.camera
    depth = linear_depth(window, camera.znear, camera.zfar, _into(self, 1))
    if sys.platform == "darwin":
        depth = self._resize_image(depth)
    if flags & RenderFlags.DEPTH_ONLY:
        return depth
    kind, channels = (GL.GL_RGBA, 4) if flags & RenderFlags.RGBA else (GL.GL_RGB, 3)
    into = _into(self, 0) if channels == 3 else None
    color = np.flip(_read_pixels(width, height, kind, channels, into), axis=0)
    if sys.platform == "darwin":
        color = self._resize_image(color, True)
    return color, depth


def _read_color_buf(self: Any) -> NDArray[np.uint8]:
    """pyrender's ``Renderer.read_color_buf``: the default framebuffer's colour."""
    from OpenGL import GL

    width, height = self.viewport_width, self.viewport_height
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
    GL.glReadBuffer(GL.GL_FRONT)
    color = np.flip(_read_pixels(width, height, GL.GL_RGB, 3, _into(self, 0)), axis=0)
    if sys.platform == "darwin":
        color = self._resize_image(color, True)
    return color


def _into(renderer: Any, which: int) -> Any:
    """The colour (0) or depth (1) array :func:`reading_into` gave, or None."""
    into = getattr(renderer, _INTO, None)
    return None if into is None else into[which]


def _read_pixels(
    width: int, height: int, kind: int, channels: int, into: NDArray[Any] | None = None
) -> NDArray[Any]:
    """``glReadPixels`` of the whole viewport into a new array (or colour ``into`` a
    caller's), rows bottom first: depth as ``(H, W) float32``, colour as ``(H, W,
    channels) uint8``.

    PyOpenGL's own call fills an array it has zeroed and, for bytes, copies
    that into a ``bytes`` object, which pyrender then wraps: two passes over
    the image that the pixels do not need.  The transfer modes are PyOpenGL's
    for its own arrays (``SetupPixelRead``), so the bytes are the same.  Colour
    is read-only, as pyrender's was; depth is writable, as pyrender's was.
    """
    from OpenGL import GL, images

    if kind == GL.GL_DEPTH_COMPONENT:
        pixels: NDArray[Any] = np.empty((height, width), dtype=np.float32)
        kind_of_value = GL.GL_FLOAT
    elif into is not None:
        if into.shape != (height, width, channels) or not into.flags.c_contiguous:
            raise ValueError(f"cannot read {width}×{height} colour into {into.shape}")
        pixels, kind_of_value = into, GL.GL_UNSIGNED_BYTE
    else:
        pixels = np.empty((height, width, channels), dtype=np.uint8)
        kind_of_value = GL.GL_UNSIGNED_BYTE
    images.setupDefaultTransferMode()
    images.rankPacking(3)  # what SetupPixelRead sets for a (width, height) read
    GL.glReadPixels(0, 0, width, height, kind, kind_of_value, pixels)
    if kind != GL.GL_DEPTH_COMPONENT and into is None:
        pixels.flags.writeable = False  # as pyrender's view of bytes: hashed as it is
    return pixels

"""Headless rendering through pyrender: one renderer per process and size, reused.

:func:`renderer` hands out the process's renderer for a size and backend.  A
renderer is never deleted while the process runs: EGL's ``delete()``
terminates the display that every EGL renderer in the process shares.  Work
spread over processes must *spawn* them: a fork()ed child of a process that
has made an llvmpipe context hangs.
"""

from __future__ import annotations

import ctypes
import functools
from typing import Any

import numpy as np

from harness._arrays import FloatArray
from harness.backend import select_backend
from harness.errors import RendererUnavailable
from harness.image import RenderedImage
from harness.provenance import Provenance, collect_provenance
from harness.stage import Stage


class Renderer:
    """Renders the :class:`~harness.stage.Stage` at one size with one backend."""

    def __init__(self, width: int, height: int, backend: str) -> None:
        select_backend(backend)
        try:
            import pyrender

            _key_contexts_by_address()

            self._offscreen: Any = pyrender.OffscreenRenderer(width, height)
        except Exception as exc:  # pyrender raises bare Exceptions and OpenGL errors
            raise RendererUnavailable(_explain(backend, exc)) from None
        self.width, self.height, self.backend = width, height, backend
        self.stage = Stage()
        self._provenance: Provenance | None = None

    def render(self, cube_pose: FloatArray, pivot: tuple[float, float, float]) -> RenderedImage:
        """Colour ``(H, W, 3) uint8`` and depth ``(H, W) float32`` of the cube at ``cube_pose``."""
        self.stage.place(cube_pose, pivot)
        color, depth = self._offscreen.render(self.stage.scene)
        # pyrender hands back views flipped to top-down rows; kept as views, not copied.
        return RenderedImage(color=color[..., :3].astype(np.uint8, copy=False), depth=depth)

    @property
    def provenance(self) -> Provenance:
        """Where these pixels came from; read from the live GL context once."""
        if self._provenance is None:
            self._offscreen._platform.make_current()
            self._provenance = collect_provenance(self.backend)
        return self._provenance


@functools.cache
def renderer(width: int, height: int, backend: str) -> Renderer:
    """The process's renderer for ``width × height`` on ``backend``."""
    return Renderer(width, height, backend)


def _key_contexts_by_address() -> None:
    """Make PyOpenGL's current-context handle usable as a dictionary key.

    With PyOpenGL 3.1.5+ on OSMesa, every ``GetCurrentContext()`` returns a new
    ``OSMesaContext_pointer`` object, and two of them never compare equal.
    pyrender keys its shader-program cache on that handle, so the cache
    missed on every render: each frame recompiled its shaders, which cost
    about 3 MB of llvmpipe JIT code per mesh per frame (never freed while
    the context lives) and half the render time.  Keying on the address the
    handle points at restores the cache.  The shaders, and so the pixels,
    are the same.
    """
    import OpenGL.contextdata as contextdata

    original = contextdata.getContext
    if getattr(original, "keyed_by_address", False):
        return

    def get_context(context: Any = None) -> Any:
        handle = original(context)
        return handle if isinstance(handle, int) else ctypes.cast(handle, ctypes.c_void_p).value

    get_context.keyed_by_address = True  # type: ignore[attr-defined]
    contextdata.getContext = get_context


def _explain(backend: str, exc: Exception) -> str:
    hint = {
        "osmesa": "OSMesa comes from Debian's libosmesa6 (apt-get install libosmesa6), "
        "and needs PyOpenGL 3.1.5 or later",
        "egl": "EGL comes from Debian's libegl1 and libegl-mesa0, or a GPU driver",
    }[backend]
    return f"cannot start the {backend} renderer: {type(exc).__name__}: {exc}. {hint}"

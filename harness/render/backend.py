"""Choosing the OpenGL platform before anything imports OpenGL.

PyOpenGL reads ``PYOPENGL_PLATFORM`` once, when ``OpenGL`` is first imported,
so the backend of a process is fixed by the first renderer it makes.
``osmesa`` (Mesa's off-screen rasteriser, no anti-aliasing) is the default
and what the goldens are made with; ``egl`` (Mesa's software EGL here, or a
GPU's) renders with 4× MSAA, so it differs from OSMesa along edges.
"""

from __future__ import annotations

import os
import sys

from harness.errors import RendererUnavailable

BACKENDS = ("osmesa", "egl")
DEFAULT_BACKEND = "osmesa"
ENVIRONMENT_VARIABLE = "HARNESS_BACKEND"


def default_backend() -> str:
    """``$HARNESS_BACKEND`` if set, else ``osmesa``."""
    return os.environ.get(ENVIRONMENT_VARIABLE, DEFAULT_BACKEND)


def select_backend(backend: str) -> None:
    """Point PyOpenGL at ``backend``; raise if OpenGL is already loaded for another one."""
    if backend not in BACKENDS:
        raise RendererUnavailable(
            f"backend {backend!r} is not supported; choose one of {', '.join(BACKENDS)}"
        )
    current = os.environ.get("PYOPENGL_PLATFORM")
    if "OpenGL" in sys.modules:
        if current != backend:
            raise RendererUnavailable(
                f"OpenGL was already loaded for platform {current!r} in this process; "
                f"backend {backend!r} needs a new process"
            )
        return
    os.environ["PYOPENGL_PLATFORM"] = backend

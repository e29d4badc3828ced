"""Checks of the installed packages that pip cannot express.

pyrender 0.1.45 pins ``PyOpenGL==3.1.0``, so ``pip install`` of the harness
brings in a PyOpenGL that cannot create an OSMesa context; the fix is a
second install step (README, "Use it in your project").  It is detected
here, before OpenGL is imported, from the installed distribution's version.
"""

from __future__ import annotations

import re
from importlib import metadata

from harness.errors import RendererUnavailable

PYOPENGL_MINIMUM = (3, 1, 5)
PYOPENGL_FIX = "python -m pip install PyOpenGL==3.1.10"


def require_pyopengl(installed: str | None = None) -> None:
    """Raise, naming the fix, when the installed PyOpenGL is older than 3.1.5."""
    if installed is None:
        try:
            installed = metadata.version("PyOpenGL")
        except metadata.PackageNotFoundError:
            raise RendererUnavailable(f"PyOpenGL is not installed; run: {PYOPENGL_FIX}") from None
    numbers = tuple(int(n) for n in re.findall(r"\d+", installed)[:3])
    if numbers < PYOPENGL_MINIMUM:
        raise RendererUnavailable(
            f"PyOpenGL {installed} is installed (pyrender pins it), but rendering needs 3.1.5 "
            f"or later; run: {PYOPENGL_FIX}"
        )

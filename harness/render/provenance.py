"""Where pixels came from: GL strings, library versions and the CPU.

llvmpipe's output can differ slightly between CPU vendors and Mesa versions,
so every golden records this, and ``check`` shows both sides when a frame
fails on a machine unlike the one that made the goldens.
"""

from __future__ import annotations

import platform
import re
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Any


@dataclass(frozen=True, kw_only=True)
class Provenance:
    backend: str
    gl_renderer: str
    gl_version: str
    mesa_version: str
    pyrender: str
    pyopengl: str
    numpy: str
    cpu_vendor: str
    cpu_model: str

    def to_dict(self) -> dict[str, str]:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> Provenance:
        return cls(**{name: str(values.get(name, "")) for name in cls.__dataclass_fields__})

    def differences(self, other: Provenance) -> list[str]:
        """``field: ours != theirs`` for every field that differs."""
        ours, theirs = self.to_dict(), other.to_dict()
        return [f"{k}: {theirs[k]!r} -> {ours[k]!r}" for k in ours if ours[k] != theirs[k]]


def collect_provenance(backend: str) -> Provenance:
    """Read the GL strings of the current context and the installed versions."""
    from OpenGL import GL

    def gl_string(name: int) -> str:
        value = GL.glGetString(name)
        return value.decode() if isinstance(value, bytes) else str(value)

    version = gl_string(GL.GL_VERSION)
    mesa = re.search(r"Mesa (\S+)", version)
    vendor, model = _cpu()
    return Provenance(
        backend=backend,
        gl_renderer=gl_string(GL.GL_RENDERER),
        gl_version=version,
        mesa_version=mesa.group(1) if mesa else "",
        pyrender=metadata.version("pyrender"),
        pyopengl=metadata.version("PyOpenGL"),
        numpy=metadata.version("numpy"),
        cpu_vendor=vendor,
        cpu_model=model,
    )


def _cpu() -> tuple[str, str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.machine(), platform.processor()
    fields = dict(
        line.split(":", 1) for line in text.splitlines() if ":" in line and line.count(":") >= 1
    )
    fields = {k.strip(): v.strip() for k, v in fields.items()}
    return fields.get("vendor_id", platform.machine()), fields.get("model name", "")

"""Where pixels came from: the renderer, GL strings, library versions and the CPU.

A run records all of it (``results.json``, the report); goldens only what their pixels
depend on, :data:`RENDERER_FIELDS` (the backend and the GL renderer string), so the same
pixels give the same files on every machine.  ``check`` names the renderer fields that
differ when a frame fails against goldens another renderer made.
"""

from __future__ import annotations

import platform
import re
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

#: The fields a golden records: what made its pixels, never the machine that ran it.
RENDERER_FIELDS = ("backend", "gl_renderer")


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

    def renderer(self) -> dict[str, str]:
        """The fields of :data:`RENDERER_FIELDS`: what a golden records of its pixels' source."""
        return {name: getattr(self, name) for name in RENDERER_FIELDS}

    def renderer_differences(self, recorded: dict[str, Any]) -> list[str]:
        """``field: 'recorded' -> 'ours'`` for each renderer field that differs from what a
        golden ``recorded`` (a field it lacks is not told)."""
        return [
            f"{name}: {str(recorded[name])!r} -> {getattr(self, name)!r}"
            for name in RENDERER_FIELDS
            if name in recorded and str(recorded[name]) != getattr(self, name)
        ]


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

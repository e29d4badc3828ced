"""harness.render.provenance: the record of where pixels came from, and how two records differ.

Reading the GL strings needs a live context: tests/render/test_renderer.py checks
:func:`~harness.render.provenance.collect_provenance` through a real renderer.
"""

from __future__ import annotations

import platform
from dataclasses import fields, replace
from pathlib import Path

import pytest

from harness.render import provenance
from harness.render.provenance import Provenance

MADE = Provenance(
    backend="osmesa", gl_renderer="llvmpipe (LLVM 15.0.6, 256 bits)",
    gl_version="4.5 (Core Profile) Mesa 22.3.6", mesa_version="22.3.6", pyrender="0.1.45",
    pyopengl="3.1.10", numpy="2.4.6", cpu_vendor="GenuineIntel", cpu_model="Xeon",
)  # fmt: skip


def test_round_trips_through_a_dict() -> None:
    values = MADE.to_dict()
    assert list(values) == [f.name for f in fields(Provenance)]
    assert Provenance.from_dict(values) == MADE


def test_from_dict_reads_an_older_manifest_with_fields_missing_or_extra() -> None:
    old = {"backend": "osmesa", "gl_renderer": "llvmpipe", "retired_field": "x"}
    read = Provenance.from_dict(old)
    assert read.backend == "osmesa"
    assert read.gl_renderer == "llvmpipe"
    assert read.mesa_version == ""
    assert Provenance.from_dict({"numpy": 2}).numpy == "2"  # values are strings


def test_a_golden_records_the_renderer_and_nothing_of_the_machine() -> None:
    assert MADE.renderer() == {
        "backend": "osmesa",
        "gl_renderer": "llvmpipe (LLVM 15.0.6, 256 bits)",
    }
    other_cpu = replace(MADE, cpu_vendor="AuthenticAMD", cpu_model="AMD EPYC 7B13")
    assert other_cpu.renderer() == MADE.renderer()


def test_renderer_differences_name_the_renderer_fields_recorded_then_ours() -> None:
    recorded = MADE.to_dict()  # an older manifest recorded every field
    assert (
        replace(MADE, cpu_vendor="AuthenticAMD", mesa_version="23.0.0").renderer_differences(
            recorded
        )
        == []
    )
    wider = replace(MADE, gl_renderer="llvmpipe (LLVM 15.0.6, 128 bits)", backend="egl")
    assert wider.renderer_differences(recorded) == [
        "backend: 'osmesa' -> 'egl'",
        "gl_renderer: 'llvmpipe (LLVM 15.0.6, 256 bits)' -> 'llvmpipe (LLVM 15.0.6, 128 bits)'",
    ]
    assert wider.renderer_differences({"backend": "egl"}) == []  # a field not recorded


def test_cpu_is_read_from_proc_cpuinfo(monkeypatch: pytest.MonkeyPatch) -> None:
    text = "processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B13\nflags\t: a:b\n"
    monkeypatch.setattr(Path, "read_text", lambda self, *a, **k: text)
    assert provenance._cpu() == ("AuthenticAMD", "AMD EPYC 7B13")


def test_cpu_falls_back_to_platform_without_proc(monkeypatch: pytest.MonkeyPatch) -> None:
    def unreadable(self: Path, *args: object, **kwargs: object) -> str:
        raise OSError("no /proc here")

    monkeypatch.setattr(Path, "read_text", unreadable)
    assert provenance._cpu() == (platform.machine(), platform.processor())

"""harness.render.backend: the OpenGL platform is chosen once, before OpenGL is imported."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from harness.errors import RendererUnavailable
from harness.render.backend import BACKENDS, DEFAULT_BACKEND, default_backend, select_backend
from tests.conftest import ROOT


def test_default_is_osmesa_unless_the_environment_says(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("HARNESS_BACKEND", raising=False)
    assert default_backend() == DEFAULT_BACKEND == "osmesa"
    monkeypatch.setenv("HARNESS_BACKEND", "egl")
    assert default_backend() == "egl"
    assert BACKENDS == ("osmesa", "egl")


def test_an_unknown_backend_is_refused_naming_the_choices() -> None:
    with pytest.raises(RendererUnavailable, match="'vulkan' is not supported; choose one of"):
        select_backend("vulkan")


def test_selecting_before_opengl_loads_sets_the_platform(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delitem(sys.modules, "OpenGL", raising=False)
    monkeypatch.delenv("PYOPENGL_PLATFORM", raising=False)
    select_backend("egl")
    assert os.environ["PYOPENGL_PLATFORM"] == "egl"


def test_once_opengl_is_loaded_another_backend_needs_a_new_process() -> None:
    code = (
        "from harness.render.backend import select_backend\n"
        "select_backend('osmesa')\n"
        "import OpenGL\n"
        "select_backend('osmesa')\n"  # the same one again is fine
        "try:\n"
        "    select_backend('egl')\n"
        "except Exception as exc:\n"
        "    print(type(exc).__name__, exc)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert done.stdout == (
        "RendererUnavailable OpenGL was already loaded for platform 'osmesa' in this process; "
        "backend 'egl' needs a new process\n"
    )

"""harness.render.installed: an old PyOpenGL (pyrender's pin) stops the harness with the fix."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.cli import main
from harness.errors import RendererUnavailable
from harness.render.installed import require_pyopengl
from harness.render.renderer import PyrenderRenderer


@pytest.mark.parametrize("version", ["3.1.0", "3.1.4", "2.0", "3.0.9"])
def test_older_than_3_1_5_names_the_fix(version: str) -> None:
    with pytest.raises(RendererUnavailable) as raised:
        require_pyopengl(version)
    message = str(raised.value)
    assert f"PyOpenGL {version} is installed" in message
    assert message.endswith("run: python -m pip install PyOpenGL==3.1.10")
    assert "\n" not in message


@pytest.mark.parametrize("version", ["3.1.5", "3.1.10", "3.2.0", "4"])
def test_3_1_5_or_later_is_fine(version: str) -> None:
    require_pyopengl(version)


def test_the_cli_stops_with_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # a fresh renderer in this process, where the version is patched (not a render
    # process's child, nor the process's shared renderer, which exists already) checks first
    monkeypatch.setattr("harness.render.render_process.render_process", PyrenderRenderer)
    monkeypatch.setattr("harness.render.installed.metadata.version", lambda name: "3.1.0")
    assert main(["render", "spin", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == (
        "harness render: PyOpenGL 3.1.0 is installed (pyrender pins it), but rendering needs "
        "3.1.5 or later; run: python -m pip install PyOpenGL==3.1.10\n"
    )

"""Finding and loading scene scripts (``scenes/*.py``), one failure at a time.

A script that does not parse, raises, or does not assign a :class:`Scene` to
``SCENE`` becomes a :class:`LoadFailure` naming the file and the cause; the
other scripts still load.
"""

from __future__ import annotations

import importlib.util
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

from harness.errors import SceneError
from harness.scene import Scene


@dataclass(frozen=True, kw_only=True)
class LoadedScene:
    script: Path
    scene: Scene


@dataclass(frozen=True, kw_only=True)
class LoadFailure:
    script: Path
    message: str

    @property
    def name(self) -> str:
        """The script's stem: the best name a broken script has."""
        return self.script.stem


@dataclass(frozen=True, kw_only=True)
class Suite:
    """Every scene script in a folder, loaded or not."""

    scenes: tuple[LoadedScene, ...]
    failures: tuple[LoadFailure, ...]

    @property
    def names(self) -> list[str]:
        return [loaded.scene.name for loaded in self.scenes]

    def get(self, name: str) -> LoadedScene | None:
        """The loaded scene called ``name``, if there is one."""
        return next((s for s in self.scenes if s.scene.name == name), None)

    def failure(self, name: str) -> LoadFailure | None:
        """The load failure of the script that would have been scene ``name``, if any."""
        return next((f for f in self.failures if f.name == name), None)


def load_suite(folder: Path) -> Suite:
    """Load every ``*.py`` in ``folder`` not starting with ``_``, sorted by file name."""
    if not folder.is_dir():
        raise SceneError(f"{folder}: scene folder not found")
    scenes: list[LoadedScene] = []
    failures: list[LoadFailure] = []
    for script in sorted(folder.glob("*.py")):
        if script.name.startswith("_"):
            continue
        try:
            scene = load_scene(script)
        except SceneError as exc:
            failures.append(LoadFailure(script=script, message=str(exc)))
            continue
        clash = next((s for s in scenes if s.scene.name == scene.name), None)
        if clash is not None:
            failures.append(
                LoadFailure(
                    script=script,
                    message=f"{script}: scene name {scene.name!r} is already used by "
                    f"{clash.script}",
                )
            )
            continue
        scenes.append(LoadedScene(script=script, scene=scene))
    return Suite(scenes=tuple(scenes), failures=tuple(failures))


def load_scene(script: Path) -> Scene:
    """Run one scene script and return its ``SCENE``; any failure is a :class:`SceneError`."""
    module_name = f"harness_scene_{script.stem}"
    try:
        source = script.read_text(encoding="utf-8")
        code = compile(source, str(script), "exec")
    except SyntaxError as exc:
        raise SceneError(f"{script}:{exc.lineno}: does not parse: {exc.msg}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{script}: cannot be read: {exc}") from None
    spec = importlib.util.spec_from_file_location(module_name, script)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        exec(code, module.__dict__)
    except SceneError as exc:
        raise SceneError(f"{script}: {exc}") from None
    except Exception as exc:
        where = _script_line(exc, script)
        raise SceneError(f"{script}{where}: raised {type(exc).__name__}: {exc}") from None
    finally:
        sys.modules.pop(module_name, None)
    scene = getattr(module, "SCENE", None)
    if not isinstance(scene, Scene):
        raise SceneError(
            f"{script}: must assign a harness.scene.Scene to SCENE, found {type(scene).__name__}"
        )
    return scene


def _script_line(exc: BaseException, script: Path) -> str:
    lines = [f.lineno for f in traceback.extract_tb(exc.__traceback__) if f.filename == str(script)]
    return f":{lines[-1]}" if lines else ""

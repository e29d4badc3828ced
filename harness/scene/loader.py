"""Finding and loading scene scripts (``scenes/*.py``), one failure at a time.

A script that does not parse, raises (anything at all while it runs,
``SystemExit`` included: only a real Ctrl-C stops the run), forces another
OpenGL platform, or does not assign a :class:`Scene` to ``SCENE`` becomes a
:class:`LoadFailure` naming the file and the cause; the other scripts still
load.  Two scripts that declare one scene name are both failures: neither
owns the name, so nothing of that scene is checked, written or removed until
one of them is renamed.

A script's path is written into its messages through
:func:`~harness.errors.printable`: a file name with a newline or another
control character in it is shown escaped, and its ``ERROR`` line stays one line.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

from harness.errors import SceneError, printable
from harness.scene.scene import Scene
from harness.timeout import WorkTimedOut, deadline

PLATFORM_VARIABLE = "PYOPENGL_PLATFORM"  # PyOpenGL reads it once, at its first import


@dataclass(frozen=True, kw_only=True)
class LoadedScene:
    script: Path
    scene: Scene


@dataclass(frozen=True, kw_only=True)
class LoadFailure:
    script: Path
    message: str
    scene: str = ""  # the scene name it declared, when it got that far

    @property
    def name(self) -> str:
        """The scene it declared, else the script's stem: the best name a broken script has
        (as the file system spells it: print it through :func:`~harness.errors.printable`)."""
        return self.scene or self.script.stem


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


def load_suite(folder: Path, timeout: float | None = None) -> Suite:
    """Load every ``*.py`` in ``folder`` not starting with ``_``, sorted by file name.

    A script that runs longer than ``timeout`` seconds is a failure to load.
    """
    if not folder.is_dir():
        raise SceneError(f"{printable(folder)}: scene folder not found")
    loaded: list[LoadedScene] = []
    failures: list[LoadFailure] = []
    for script in sorted(folder.glob("*.py")):
        if script.name.startswith("_"):
            continue
        try:
            with deadline(timeout, printable(script)):
                loaded.append(LoadedScene(script=script, scene=load_scene(script)))
        except WorkTimedOut as exc:
            failures.append(LoadFailure(script=script, message=str(exc)))
        except SceneError as exc:
            failures.append(LoadFailure(script=script, message=str(exc)))
    claims: dict[str, list[Path]] = {}
    for each in loaded:
        claims.setdefault(each.scene.name, []).append(each.script)
    scenes = [each for each in loaded if len(claims[each.scene.name]) == 1]
    for each in loaded:
        scripts = claims[each.scene.name]
        if len(scripts) > 1:
            failures.append(
                LoadFailure(
                    script=each.script,
                    scene=each.scene.name,
                    message=f"{printable(each.script)}: scene name {each.scene.name!r} is declared "
                    f"by both {' and '.join(map(printable, scripts))}; rename one (nothing of "
                    "that scene is checked, written or removed until then)",
                )
            )
    return Suite(scenes=tuple(scenes), failures=tuple(failures))


def load_scene(script: Path) -> Scene:
    """Run one scene script and return its ``SCENE``; any failure is a :class:`SceneError`."""
    module_name = f"harness_scene_{script.stem}"
    shown = printable(script)
    try:
        source = script.read_text(encoding="utf-8")
        code = compile(source, str(script), "exec")
    except SyntaxError as exc:
        raise SceneError(f"{shown}:{exc.lineno}: does not parse: {exc.msg}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{shown}: cannot be read: {_reason(exc)}") from None
    spec = importlib.util.spec_from_file_location(module_name, script)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    platform = os.environ.get(PLATFORM_VARIABLE)
    modules_before = set(sys.modules)
    try:
        exec(code, module.__dict__)
    except SceneError as exc:
        raise SceneError(f"{shown}: {exc}") from None
    except KeyboardInterrupt:
        raise  # a real Ctrl-C stops the run
    except BaseException as exc:  # SystemExit too: a script's exit is its own error
        where = _script_line(exc, script)
        raise SceneError(f"{shown}{where}: raised {type(exc).__name__}: {exc}") from None
    finally:
        sys.modules.pop(module_name, None)
        forced = os.environ.get(PLATFORM_VARIABLE)
        if forced != platform:
            _restore_platform(platform, imported=set(sys.modules) - modules_before)
    if forced != platform:
        raise SceneError(
            f"{shown}: sets {PLATFORM_VARIABLE}={forced!r}; the harness chooses the OpenGL "
            f"platform (--backend), leave it alone"
        )
    scene = getattr(module, "SCENE", None)
    if not isinstance(scene, Scene):
        raise SceneError(
            f"{shown}: must assign a harness.scene.Scene to SCENE, found {type(scene).__name__}"
        )
    return scene


def _restore_platform(platform: str | None, *, imported: set[str]) -> None:
    """Put the platform back, and forget the modules the script imported under its own
    platform (OpenGL, pyrender), so that they are imported afresh for the harness's."""
    if platform is None:
        os.environ.pop(PLATFORM_VARIABLE, None)
    else:
        os.environ[PLATFORM_VARIABLE] = platform
    for name in imported:
        sys.modules.pop(name, None)


def _reason(exc: OSError | UnicodeDecodeError) -> str:
    """Why a script cannot be read, without its path again (an OSError repeats it)."""
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc)


def _script_line(exc: BaseException, script: Path) -> str:
    lines = [f.lineno for f in traceback.extract_tb(exc.__traceback__) if f.filename == str(script)]
    return f":{lines[-1]}" if lines else ""

"""What one worker does with one task: render a sub-scene and judge it, or render it for update.

In: a :class:`UnitTask` (the scene's script and the frames to render); out: its
:class:`UnitOutcome`.  The worker loads the script itself and, for the command, renders
through a render process of its own (:mod:`harness.render.render_process`), started on
its first task and kept; ``check`` writes evidence straight into the run's out folder,
``update`` returns each frame's primary image for the parent to commit.  With ``-j 1``
it runs in the parent, the same way; the pytest plugin renders in its own process.
"""

from __future__ import annotations

import os
import resource
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from harness.errors import RenderFailed
from harness.render.provenance import Provenance
from harness.render.renderer import PyrenderRenderer, render_frames, shared_renderer
from harness.results.model import CheckResult, FrameResult, SceneResult, Status
from harness.run.checkbook import CheckBook
from harness.run.evidence import EvidenceFolder
from harness.run.invocation import AS_INSTALLED, Invocation
from harness.run.runner import PrimaryRender, check_scene, primary_render
from harness.run.units import sub_scene
from harness.scene.loader import load_scene
from harness.scene.scene import Scene
from harness.scene.selection import needed_part
from harness.store.golden import GoldenStore
from harness.timeout import WorkTimedOut, deadline

if TYPE_CHECKING:
    from harness.render.render_process import RenderProcess


@dataclass(frozen=True, kw_only=True)
class UnitTask:
    """Frames of one scene to render, and everything a fresh process needs to do it."""

    key: str
    command: str  # "check" or "update"
    script: str
    scene: str
    frames: tuple[str, ...]
    golden: str
    out: str | None  # evidence folder (check only)
    backend: str
    timeout: float | None
    in_worker: bool = True
    hints: Invocation = AS_INSTALLED  # how the commands a result suggests are spelled
    named: tuple[str, ...] | None = None  # update SCENE/FRAME: only these frames' goldens
    verify: bool = False  # check --verify
    size: tuple[int, int] | None = None  # the scene's: the renderer starts in a context of it
    render_apart: bool = False  # render in the render process (harness.render.render_process)


@dataclass(frozen=True, kw_only=True)
class UnitOutcome:
    """A task's result: the sub-scene's result, and for ``update`` the primary renders."""

    key: str
    result: SceneResult
    renders: tuple[PrimaryRender, ...] = ()
    provenance: Provenance | None = None
    worker: int = field(default_factory=os.getpid)
    peak_rss_kib: int = 0


_SCENES: dict[str, Scene] = {}  # a worker's scenes, by script path


def run_unit(task: UnitTask) -> UnitOutcome:
    """Run ``task``; a timeout becomes the unit's error, anything else propagates.

    The renderer is started first, outside the time limit: starting it is the
    worker's cost, paid once, not the unit's.
    """
    what = f"{task.scene} ({', '.join(task.frames[:3])}{'…' if len(task.frames) > 3 else ''})"
    renderer = _renderer(task)
    try:
        if task.size is not None:  # the process's start, outside the unit's time limit
            renderer.open(task.size)  # the context provenance is read in is one the scene uses
        renderer.provenance  # noqa: B018
        with deadline(task.timeout, what, end_process=task.in_worker):
            outcome = _run(task)
    except (WorkTimedOut, RenderFailed) as exc:  # the rest of the run goes on
        outcome = failed_unit(task, _SCENES.get(task.script), str(exc))
    return outcome


def _renderer(task: UnitTask) -> PyrenderRenderer | RenderProcess:
    """The process's renderer, or with ``render_apart`` its render process."""
    if task.render_apart:
        from harness.render.render_process import render_process

        return render_process(task.backend)
    return shared_renderer(task.backend)


def failed_unit(task: UnitTask, scene: Scene | None, message: str) -> UnitOutcome:
    """A unit that produced nothing: the scene's error, and each of its frames an error."""
    frames: tuple[FrameResult, ...] = ()
    if scene is not None:
        frames = tuple(
            FrameResult(
                scene=task.scene,
                frame=name,
                status=Status.ERROR,
                tolerance=scene.tolerance,
                message=message,
            )
            for name in task.frames
        )
    result = SceneResult(
        scene=task.scene,
        script=task.script,
        frames=frames,
        error=message,
        declared=len(task.frames),
    )
    return UnitOutcome(key=task.key, result=result, peak_rss_kib=_peak_rss_kib())


def remember_scene(script: str, scene: Scene) -> None:
    """Hand a scene already loaded in this process to :func:`run_unit` (``-j 1``)."""
    _SCENES[script] = scene


def _run(task: UnitTask) -> UnitOutcome:
    scene = _scene(task)
    if task.named is not None:  # the named frames, and the frames their checks need
        part = needed_part(scene, frozenset(task.named))
    else:
        part = sub_scene(scene, task.frames)
    renderer = _renderer(task)
    store = GoldenStore(Path(task.golden))
    if task.command == "check":
        evidence = None
        if task.out is not None:
            evidence = EvidenceFolder(Path(task.out), golden_root=store.root)
        result = check_scene(
            part,
            Path(task.script),
            store,
            renderer,
            evidence,
            hints=task.hints,
            verify=task.verify,
        )
        renders: tuple[PrimaryRender, ...] = ()
    else:
        book = CheckBook(part, None)
        checks: list[CheckResult] = []
        kept: list[PrimaryRender] = []
        for rendered in render_frames(part, renderer):
            checks.extend(book.add(rendered))
            if task.named is None or rendered.frame.name in task.named:
                kept.append(primary_render(rendered, scene, renderer))
        result = SceneResult(
            scene=part.name,
            script=task.script,
            checks=tuple(checks),
            declared=len(kept),
        )
        renders = tuple(kept)
    return UnitOutcome(
        key=task.key,
        result=result,
        renders=renders,
        provenance=renderer.provenance,
        peak_rss_kib=_peak_rss_kib(),
    )


def _scene(task: UnitTask) -> Scene:
    scene = _SCENES.get(task.script)
    if scene is None:
        scene = _SCENES[task.script] = load_scene(Path(task.script))
    return scene


def _peak_rss_kib() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

"""``check`` and ``update`` of a suite as work units: in this process (``-j 1``) or in workers.

In: a loaded suite, the selected scene names and :class:`RunOptions`; out: the run's
:class:`~harness.results.model.RunResult`, its scenes in declared order for every ``-j``.
The scenes are split into units (:mod:`harness.run.units`), a shard keeps its part
(:class:`~harness.results.work.Shard`), the units run as tasks, here or in workers
(:mod:`harness.run.parallel`), and ``update``'s goldens are staged and committed here.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from harness.errors import UpdateInterrupted
from harness.judge.audit import warning_notes
from harness.render.provenance import Provenance
from harness.results.model import RunResult, SceneResult
from harness.results.work import PlannedScene, Shard, WorkRecord, WorkUnit
from harness.run.invocation import AS_INSTALLED, Invocation
from harness.run.jobs import worker_count
from harness.run.parallel import run_in_workers
from harness.run.runner import finish_update, not_written, remove_orphans, stage_frame
from harness.run.shard import goldens_digest
from harness.run.units import reassemble, split_scene
from harness.run.workers import UnitOutcome, UnitTask, failed_unit, remember_scene, run_unit
from harness.scene.loader import LoadedScene, Suite
from harness.scene.selection import Selection
from harness.store.golden import GoldenStore, SceneUpdate
from harness.store.orphans import Claims, Orphan, find_orphans
from harness.store.variants import choose

OnScene = Callable[[SceneResult], None]
OnUnit = Callable[[UnitTask, UnitOutcome], None]


@dataclass(frozen=True, kw_only=True)
class RunOptions:
    command: str  # "check" or "update"
    golden: Path
    out: Path | None  # evidence folder, already reset (check)
    backend: str
    jobs: int = 1
    timeout: float | None = None
    shard: Shard | None = None
    hints: Invocation = AS_INSTALLED
    selection: Selection | None = None  # update SCENE/FRAME
    verify: bool = False  # check: decode every golden, even where the fast path would pass
    render_apart: bool = False  # render in a render process (harness.render.render_process)
    allow_orphans: bool = False  # check: goldens no frame claims are noted, and fail nothing


def plan(suite: Suite, names: list[str]) -> tuple[PlannedScene, ...]:
    """The selected scenes and their units, in declared order."""
    return tuple(
        PlannedScene(
            scene=loaded.scene.name,
            script=str(loaded.script),
            frames=tuple(frame.name for frame in loaded.scene.frames),
            units=split_scene(loaded.scene),
        )
        for loaded in suite.scenes
        if not names or loaded.scene.name in names
    )


def run_suite(
    suite: Suite,
    names: list[str],
    options: RunOptions,
    on_scene: OnScene | None = None,
    on_unit: OnUnit | None = None,
    on_note: Callable[[str], None] | None = None,
) -> RunResult:
    """Run the selected scenes' units (this shard's only).

    ``on_unit`` hears each task come back, ``on_scene`` each scene finish, and
    ``on_note`` the run's notes as soon as they are known: for ``check``, that the
    goldens of some scenes were made by another renderer, before any scene is done.
    """
    planned = plan(suite, names)
    units = [unit for scene in planned for unit in scene.units]
    chosen = set(u.key for u in (options.shard.select(units) if options.shard else units))
    renders = sum(
        len(frame.representations) * loaded.scene.size[0] * loaded.scene.size[1] / 256**2
        for loaded in _selected(suite, names)
        for frame in loaded.scene.frames
    )
    shards = options.shard.total if options.shard else 1
    options = replace(options, jobs=worker_count(options.jobs, renders / shards))  # -j 0: resolved
    failures = [f for f in suite.failures if not names or f.name in names]
    if options.shard is not None and options.shard.index != 1:
        failures = []
    store = GoldenStore(options.golden)
    runs = [
        SceneRun(
            loaded,
            [u for u in scene.units if u.key in chosen],
            options,
            store,
            named=options.selection.named(scene.scene) if options.selection else None,
        )
        for loaded, scene in zip(_selected(suite, names), planned, strict=True)
    ]
    runs = [run for run in runs if run.units]
    failed = tuple(
        SceneResult(scene=f.name, script=str(f.script), error=f.message) for f in failures
    )
    for result in failed:
        if on_scene:
            on_scene(result)
    by_key = {task.key: run for run in runs for task in run.tasks}
    provenance: list[Provenance] = []
    notes: list[str] = []

    def done(task: UnitTask, outcome: UnitOutcome) -> None:
        run = by_key[task.key]
        if outcome.result.error:
            outcome = failed_unit(task, run.loaded.scene, outcome.result.error)
        if outcome.provenance is not None and not provenance:
            provenance.append(outcome.provenance)
            if options.command == "check":
                notes.extend(renderer_notes(store, planned, outcome.provenance, options.backend))
                for note in notes:
                    if on_note:
                        on_note(note)
        if on_unit:
            on_unit(task, outcome)
        finished = run.take(task, outcome)
        if finished is not None and on_scene:
            on_scene(finished)

    tasks = [task for run in runs for task in run.tasks]
    try:
        if worker_count(options.jobs) == 1:
            for run in runs:
                remember_scene(str(run.loaded.script), run.loaded.scene)
            for task in tasks:
                done(task, run_unit(task))
        elif tasks:
            run_in_workers(
                tasks,
                worker_count(options.jobs),
                done,
                lambda task, message: failed_unit(task, by_key[task.key].loaded.scene, message),
            )
        results = failed + tuple(run.result() for run in runs)
        if options.command == "update" and not names and not suite.failures and not options.shard:
            results += remove_orphans(store, suite.names)
    except BaseException as exc:
        landed = tuple(run.loaded.scene.name for run in runs if run.landed())
        for run in runs:
            run.abandon()
        if isinstance(exc, KeyboardInterrupt) and options.command == "update":
            removed = exc.updated if isinstance(exc, UpdateInterrupted) else ()  # an orphan's
            said = tuple(dict.fromkeys((*landed, *removed)))
            raise UpdateInterrupted(said) from None  # says which scenes' goldens are new
        raise
    work = WorkRecord(
        shard=options.shard,
        out=str(options.out) if options.out is not None else "",
        goldens_sha256=goldens_digest(store, [s.scene for s in planned]),
        plan=planned,
        units=tuple(u.key for u in units if u.key in chosen),
        failures=tuple(f.name for f in failures),
    )
    orphans: tuple[Orphan, ...] = ()
    if options.command == "check":
        claims = _claims(suite, names, planned, chosen, options.shard)
        update = functools.partial(options.hints.command, "update", backend=False)
        orphans = tuple(find_orphans(store, claims, update))
    return RunResult(
        command=options.command,
        scenes=results,
        provenance=provenance[0] if provenance else None,
        work=work,
        orphans=orphans,
        orphans_allowed=options.allow_orphans,
        notes=tuple(notes),
    )


def renderer_notes(
    store: GoldenStore, planned: tuple[PlannedScene, ...], run: Provenance, backend: str
) -> list[str]:
    """One note per way this run's renderer differs from the one that made the goldens the
    planned scenes are judged against, naming those scenes."""
    scenes_by_difference: dict[str, list[str]] = {}
    for scene in planned:
        manifest = choose(store, scene.scene, backend).manifest
        if manifest is not None:
            differences = "; ".join(run.renderer_differences(manifest.provenance))
            if differences:
                scenes_by_difference.setdefault(differences, []).append(scene.scene)
    return [
        f"this renderer is not the one that made the goldens of {', '.join(scenes)}: {how}"
        for how, scenes in scenes_by_difference.items()
    ]


def _claims(
    suite: Suite,
    names: list[str],
    planned: tuple[PlannedScene, ...],
    chosen: set[str],
    shard: Shard | None,
) -> Claims:
    """What this run covers: a scene's frames where it holds the scene's first unit, and
    the folders nothing claims only for the whole suite, in its first shard."""
    return Claims(
        frames={
            scene.scene: frozenset(scene.frames)
            for scene in planned
            if scene.units and scene.units[0].key in chosen
        },
        claimed=frozenset(suite.names) | {failure.name for failure in suite.failures},
        whole_suite=not names and (shard is None or shard.index == 1),
    )


TASKS_PER_WORKER = 2  # a scene is cut into at most this many tasks per worker


def _chunks(units: list[WorkUnit], pieces: int) -> list[list[WorkUnit]]:
    """``units`` in declared order, cut into at most ``pieces`` runs of about equal renders.

    A task costs a golden manifest read and a sub-scene; a unit is often one
    frame, so units travel to workers in runs, enough of them to keep every
    worker busy.
    """
    total = sum(u.renders for u in units)
    size = max(1, -(-total // max(1, pieces)))  # renders a run, rounded up
    runs: list[list[WorkUnit]] = []
    load = 0
    for unit in units:
        if not runs or load >= size:
            runs.append([])
            load = 0
        runs[-1].append(unit)
        load += unit.renders
    return runs


def unit_task(
    loaded: LoadedScene,
    frames: tuple[str, ...],
    options: RunOptions,
    named: frozenset[str] | None = None,
) -> UnitTask:
    """The task that renders ``frames`` of ``loaded``'s scene (``named``: see UnitTask)."""
    return UnitTask(
        key=f"{loaded.scene.name}/{frames[0]}",
        command=options.command,
        script=str(loaded.script),
        scene=loaded.scene.name,
        frames=frames,
        golden=str(options.golden),
        out=None if options.out is None else str(options.out),
        backend=options.backend,
        timeout=options.timeout,
        in_worker=worker_count(options.jobs) > 1,
        hints=options.hints,
        verify=options.verify,
        named=None if named is None else tuple(f for f in frames if f in named),
        size=loaded.scene.size,
        render_apart=options.render_apart,
    )


def _selected(suite: Suite, names: list[str]) -> list[LoadedScene]:
    return [s for s in suite.scenes if not names or s.scene.name in names]


class SceneRun:
    """One scene's tasks, their outcomes as they arrive, and (update) its staged goldens."""

    def __init__(
        self,
        loaded: LoadedScene,
        units: list[WorkUnit],
        options: RunOptions,
        store: GoldenStore,
        named: frozenset[str] | None = None,
    ) -> None:
        self.loaded, self.units, self.options, self.store = loaded, units, options, store
        self.named = named  # update: only these frames' goldens are written
        jobs = worker_count(options.jobs)
        pieces = 1 if jobs == 1 or named is not None else TASKS_PER_WORKER * jobs
        order = [f.name for f in loaded.scene.frames]
        groups = []
        for chunk in _chunks(units, pieces):
            chosen = {f for unit in chunk for f in unit.frames}
            groups.append(tuple(f for f in order if f in chosen))
        self.tasks = [unit_task(loaded, frames, options, named) for frames in groups]
        self.parts: dict[str, SceneResult] = {}
        self.staging: SceneUpdate | None = None
        self.final: SceneResult | None = None

    def take(self, task: UnitTask, outcome: UnitOutcome) -> SceneResult | None:
        """Keep a task's outcome; when it was the scene's last, return the scene's result."""
        part = outcome.result
        if self.options.command == "update" and not part.error:
            if self.staging is None and outcome.provenance is not None:
                scene = self.loaded.scene
                self.staging = SceneUpdate(
                    self.store,
                    scene.name,
                    scene.tolerance,
                    outcome.provenance,
                    keep_others=self.named is not None,
                )
            assert self.staging is not None
            frames = tuple(stage_frame(self.staging, self.loaded.scene, r) for r in outcome.renders)
            part = replace(part, frames=frames)
        self.parts[task.key] = part
        if len(self.parts) < len(self.tasks):
            return None
        whole = reassemble(
            self.loaded.scene, str(self.loaded.script), [self.parts[t.key] for t in self.tasks]
        )
        if self.options.command == "update":
            whole = replace(whole, notes=(*warning_notes(self.loaded.scene), *whole.notes))
            if self.staging is None:
                whole = not_written(whole)
            else:
                whole = finish_update(self.staging, whole)
        self.final = whole
        return whole

    def landed(self) -> bool:
        """Whether this scene's new goldens are in place (asked when the run stopped)."""
        if self.final is not None:
            return self.final.written
        return self.staging is not None and self.staging.landed()

    def abandon(self) -> None:
        """The run stopped: whatever this scene staged is removed."""
        if self.staging is not None and self.final is None:
            self.staging.discard()

    def result(self) -> SceneResult:
        assert self.final is not None, f"{self.loaded.scene.name}: not every unit came back"
        return self.final

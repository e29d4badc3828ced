"""The main job: render every frame of a scene, judge it, and check what must agree.

In: the loaded scenes, the golden store and a :class:`~harness.render.renderer.Renderer`
(handed in: the runner never starts OpenGL itself); out: a
:class:`~harness.results.model.SceneResult` per scene.  ``check`` judges each frame
against its golden and evaluates the checks; ``update`` also audits every frame, and
swaps in the goldens only if every frame rendered and passed and every check held.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from harness.errors import GoldenError, HarnessError, RenderFailed, UpdateInterrupted
from harness.files.image_files import is_lfs_pointer
from harness.geometry.types import FloatArray
from harness.judge.audit import FrameAudit, audit_frame, warning_notes
from harness.judge.compare import Metrics, compare, compute_metrics
from harness.judge.cross_backend import CrossRasterizerRule, compare_across
from harness.judge.explain import explain_failure, golden_transforms
from harness.render.image import RenderedImage
from harness.render.provenance import Provenance
from harness.render.renderer import RenderedFrame, Renderer, render_frames
from harness.results.model import (
    CheckResult,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
)
from harness.run.checkbook import CheckBook
from harness.run.evidence import EvidenceFolder
from harness.run.invocation import AS_INSTALLED, Invocation
from harness.scene.loader import LoadedScene, LoadFailure, Suite
from harness.scene.scene import Scene
from harness.scene.selection import Selection, needed_part
from harness.scene.tolerance import Tolerance
from harness.store import journal
from harness.store.golden import (
    GoldenStore,
    Manifest,
    SceneUpdate,
    UpdateOutcome,
    golden_scenes,
    remove_scene,
)
from harness.store.lock import command_line, golden_lock
from harness.store.variants import choose


def judge_frame(
    scene: Scene,
    rendered: RenderedFrame,
    store: GoldenStore,
    manifest: Manifest | None,
    evidence: EvidenceFolder | None,
    *,
    renderer: Renderer | None = None,
    hints: Invocation = AS_INSTALLED,
    rule: CrossRasterizerRule | None = None,
    verify: bool = False,
    goldens: Callable[[], Mapping[str, FloatArray]] | None = None,
) -> FrameResult:
    """The frame's primary image against its golden, by the strict rule or by ``rule``
    (:mod:`harness.judge.cross_backend`, for goldens another rasteriser made).

    A failing or missing frame keeps its render as evidence.  With the
    ``renderer`` at hand, a failing frame is rendered once more: if the two
    renders differ, the renderer is not deterministic and the frame is
    ``flaky`` (still a failure) rather than a regression; and it is explained
    (:mod:`harness.judge.explain`) by segmenting it.  ``hints`` spells the commands
    the result suggests.  With ``verify`` the golden is decoded and compared
    even when the hashes match the manifest.  ``goldens`` gives the primary
    transform of each golden of the scene (a failure says whose pose its render
    shows); by default they are worked out for each failing frame.
    """
    frame = rendered.frame
    label = f"{scene.name}/{frame.name}"
    result = FrameResult(  # a failure until shown otherwise
        scene=scene.name,
        frame=frame.name,
        status=Status.ERROR,
        tolerance=scene.tolerance,
        cross_rule=rule,
    )
    if rendered.error:
        return replace(result, message=rendered.error)
    primary = frame.representations[0]
    image = rendered.images[primary]
    if not verify and store.fast_match(manifest, scene.name, frame.name, image):
        return replace(result, status=Status.PASS, fast_path=True)

    def kept(golden: RenderedImage | None) -> FrameResult:
        if evidence is None:
            return result
        found = evidence.frame(scene.name, frame.name, image, golden, scene.tolerance)
        return replace(
            result,
            evidence=found,
            inputs=frame.inputs(),
            accept_command=hints.accept(label),
        )

    paths = store.paths(scene.name, frame.name)
    if not paths.color.exists():
        return replace(
            kept(None),
            status=Status.MISSING,
            message=f"no golden {paths.color}; create it with: {hints.command('update', label)}",
        )
    try:
        golden = store.load(scene.name, frame.name, scene.size)
    except GoldenError as exc:
        if is_lfs_pointer(paths.color) or is_lfs_pointer(paths.depth):
            return replace(result, message=str(exc))  # update would overwrite the LFS object
        return replace(result, message=f"{exc}; regenerate with: {hints.command('update', label)}")
    if rule is None:
        comparison = compare(image, golden, scene.tolerance)
    else:
        comparison = compare_across(image, golden, scene.tolerance, rule)
    if comparison.passed:
        return replace(result, status=Status.PASS, metrics=comparison.metrics)
    failed = kept(golden)
    status, message = Status.FAIL, "; ".join(comparison.reasons)
    explanation = None
    if renderer is not None and primary in rendered.transforms:
        transform = rendered.transforms[primary]
        if not renderer.render(transform, frame.pivot, scene.size).same_pixels(image):
            status = Status.FLAKY
            message = f"two renders differ: the renderer is not deterministic; {message}"
        entry = manifest.frames.get(frame.name) if manifest else None
        explanation = explain_failure(
            actual=image,
            actual_labels=renderer.segment(transform, frame.pivot, scene.size),
            golden=golden,
            tolerance=scene.tolerance,
            recorded_inputs=entry.inputs if entry else None,
            current_inputs=frame.inputs(),
            renderer=renderer,
            frame_name=frame.name,
            scene_name=scene.name,
            golden_transforms=(goldens or _goldens(scene, manifest))(),
        )
    return replace(
        failed,
        status=status,
        message=message,
        metrics=comparison.metrics,
        evidence=replace(failed.evidence, golden=paths.color, golden_depth=paths.depth),
        explanation=explanation,
    )


def _goldens(scene: Scene, manifest: Manifest | None) -> Callable[[], dict[str, FloatArray]]:
    """The primary transform of each golden of ``scene`` by frame name, from the inputs its
    manifest recorded (else the scene's), worked out on the first call only."""

    @functools.cache
    def work() -> dict[str, FloatArray]:
        recorded = {name: e.inputs for name, e in manifest.frames.items()} if manifest else {}
        return golden_transforms(recorded, scene.frames)

    return work


def check_scene(
    scene: Scene,
    script: Path,
    store: GoldenStore,
    renderer: Renderer,
    evidence: EvidenceFolder | None,
    *,
    hints: Invocation = AS_INSTALLED,
    verify: bool = False,
) -> SceneResult:
    """Judge every frame of ``scene`` against its golden and evaluate its checks."""
    with store.reading(scene.name):
        return _check_scene(scene, script, store, renderer, evidence, hints, verify)


def _check_scene(
    scene: Scene,
    script: Path,
    store: GoldenStore,
    renderer: Renderer,
    evidence: EvidenceFolder | None,
    hints: Invocation,
    verify: bool,
) -> SceneResult:
    judging = choose(store, scene.name, renderer.backend)
    notes, store, manifest = list(judging.notes), judging.store, judging.manifest
    error = ""
    if judging.problem:  # the scene's error; its frames are still judged, decoded
        error = f"{judging.problem}; regenerate with: {hints.command('update', scene.name)}"
    frames: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(scene, evidence)
    goldens = _goldens(scene, manifest)  # once a scene, and only if a frame fails
    try:
        for rendered in render_frames(scene, renderer):
            frames.append(
                judge_frame(
                    scene,
                    rendered,
                    store,
                    manifest,
                    evidence,
                    renderer=renderer,
                    hints=hints,
                    rule=judging.rule,
                    verify=verify,
                    goldens=goldens,
                )
            )
            checks.extend(book.add(rendered))
    except BaseException:  # a timeout, Ctrl-C: no picture is still being written after it
        if evidence is not None:
            with contextlib.suppress(Exception):  # the first error is the one to report
                evidence.finish()
        raise
    if evidence is not None:
        evidence.finish()  # the scene's pictures are on disk before its result is
    if manifest is not None and any(f.status == Status.FAIL for f in frames):
        differences = renderer.provenance.renderer_differences(manifest.provenance)
        if differences:
            notes.append("goldens were made elsewhere: " + "; ".join(differences))
            frames = [_made_elsewhere(f, tuple(differences)) for f in frames]
    return SceneResult(
        scene=scene.name,
        script=str(script),
        frames=tuple(frames),
        checks=tuple(checks),
        error=error,
        notes=tuple(notes),
        description=scene.description,
        exempt=dict(scene.exempt),
        agreement_exempt=dict(scene.agreement_exempt),
        declared=len(scene.frames),
    )


def _made_elsewhere(result: FrameResult, differences: tuple[str, ...]) -> FrameResult:
    """A failing frame's explanation, told how this renderer differs from the goldens'."""
    if result.explanation is None:
        return result
    return replace(result, explanation=replace(result.explanation, provenance_changed=differences))


def update_scene(
    scene: Scene,
    script: Path,
    store: GoldenStore,
    renderer: Renderer,
    *,
    frames: frozenset[str] | None = None,
) -> SceneResult:
    """Render, check agreement, and swap in new goldens only if everything held.

    With ``frames``, only those frames' goldens are written; the frames their
    checks need are rendered too, and every other golden stays as it is.
    A changed frame's metrics are measured against the golden it replaces.
    A problem with the scene's golden folder, or with one frame's files, is
    the scene's or the frame's error; the scene's goldens are then left as
    they were.  An interrupt raises :class:`UpdateInterrupted` naming this
    scene if its new goldens had landed.
    """
    rendered_scene = scene if frames is None else needed_part(scene, frames)
    try:
        staging = SceneUpdate(
            store, scene.name, scene.tolerance, renderer.provenance, keep_others=frames is not None
        )
    except HarnessError as exc:
        return SceneResult(scene=scene.name, script=str(script), error=str(exc))
    results: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(rendered_scene, None)
    try:
        for rendered in render_frames(rendered_scene, renderer):
            checks.extend(book.add(rendered))
            if frames is not None and rendered.frame.name not in frames:
                continue  # rendered for a check only
            result = FrameResult(
                scene=scene.name,
                frame=rendered.frame.name,
                status=Status.ERROR,
                tolerance=scene.tolerance,
                message=rendered.error,
            )
            if not rendered.error:
                primary = rendered.frame.representations[0]
                image = rendered.images[primary]
                audit = audit_frame(
                    scene, rendered.frame, rendered.transforms[primary], image, renderer
                )
                if audit.refused:
                    result = replace(result, status=Status.FAIL, message=audit.refusal())
                else:
                    result = _stage(staging, rendered, image, audit.to_manifest(), result, store)
            results.append(result)
        outcome = SceneResult(
            scene=scene.name,
            script=str(script),
            frames=tuple(results),
            checks=tuple(checks),
            description=scene.description,
            notes=warning_notes(scene),
            exempt=dict(scene.exempt),
            agreement_exempt=dict(scene.agreement_exempt),
            declared=len(rendered_scene.frames) if frames is None else len(frames),
        )
        if outcome.failed:
            staging.discard()
            note = (
                "goldens not written: every frame must render, pass the audit, "
                "and every check must hold"
            )
            kept = tuple(replace(f, update=None) for f in results)  # nothing was added or changed
            return replace(outcome, frames=kept, notes=(*outcome.notes, note))
        try:
            removed = staging.commit()
        except HarnessError as exc:
            staging.discard()
            return replace(outcome, error=f"goldens not written: {exc}")
    except RenderFailed as exc:  # its render process died: this scene's error, the rest go on
        staging.discard()
        failed = SceneResult(scene=scene.name, script=str(script), error=str(exc))
        return not_written(failed)
    except KeyboardInterrupt:
        landed = staging.landed()
        staging.discard()
        raise UpdateInterrupted((scene.name,) if landed else ()) from None
    except BaseException:
        staging.discard()
        raise
    if staging.kept:
        note = f"left alone, not named by a manifest: {', '.join(staging.kept)}"
        outcome = replace(outcome, notes=(*outcome.notes, note))
    return replace(outcome, written=True, removed=removed)


def _stage(
    staging: SceneUpdate,
    rendered: RenderedFrame,
    image: RenderedImage,
    audit: dict[str, Any],
    result: FrameResult,
    store: GoldenStore,
) -> FrameResult:
    """Stage one rendered frame; a problem with its inputs or its files is its error."""
    frame = rendered.frame
    try:
        inputs = frame.inputs()
    except Exception as exc:  # the inputs are the script's: its frame's error
        return replace(result, message=f"{result.label}: inputs: {exc!r}")
    try:
        change = staging.add(frame.name, image, inputs, audit)
    except HarnessError as exc:
        return replace(result, message=f"{result.label}: {exc}")
    metrics = None
    if change == UpdateOutcome.CHANGED:
        metrics = against_old_golden(store, result.scene, frame.name, image, result.tolerance)
    return replace(result, status=Status.PASS, update=change, metrics=metrics)


def against_old_golden(
    store: GoldenStore, scene: str, frame: str, image: RenderedImage, tolerance: Tolerance
) -> Metrics | None:
    """``image`` measured against the golden it replaces; ``None`` if that cannot be read."""
    try:
        old = store.load(scene, frame, image.size)
    except GoldenError:
        return None
    return compute_metrics(image, old, tolerance)


def run_check(
    suite: Suite,
    names: list[str],
    store: GoldenStore,
    renderer: Renderer,
    evidence: EvidenceFolder | None,
    *,
    hints: Invocation = AS_INSTALLED,
    verify: bool = False,
) -> RunResult:
    """``check`` of the scenes named (all when ``names`` is empty)."""
    results = _run(
        suite,
        names,
        lambda s: check_scene(
            s.scene, s.script, store, renderer, evidence, hints=hints, verify=verify
        ),
    )
    return RunResult(
        command="check", scenes=results, provenance=_provenance(suite, names, renderer)
    )


def run_update(
    suite: Suite,
    names: list[str],
    store: GoldenStore,
    renderer: Renderer,
    *,
    selection: Selection | None = None,
) -> RunResult:
    """``update`` of the scenes named; a full update also removes goldens of scenes now gone.

    ``selection`` narrows a scene to the frames it names (``update SCENE/FRAME``).
    One update at a time holds the golden folder; what killed updates left
    is finished or removed first.  Ctrl-C raises :class:`UpdateInterrupted`
    naming the scenes whose new goldens are in place.
    """

    def update(loaded: LoadedScene) -> SceneResult:
        frames = selection.named(loaded.scene.name) if selection else None
        return update_scene(loaded.scene, loaded.script, store, renderer, frames=frames)

    created = not store.root.exists()
    store.root.mkdir(parents=True, exist_ok=True)
    try:
        with golden_lock(store.root, command=command_line()):
            done = journal.recover(store.root)
            results = _update_all(suite, names, store, update)
    finally:
        if created and not any(store.root.iterdir()):
            store.root.rmdir()  # nothing was written: leave no empty golden folder behind
    if done and results:
        results[0] = replace(results[0], notes=(*results[0].notes, *done))
    return RunResult(
        command="update", scenes=tuple(results), provenance=_provenance(suite, names, renderer)
    )


def _update_all(
    suite: Suite,
    names: list[str],
    store: GoldenStore,
    update: Callable[[LoadedScene], SceneResult],
) -> list[SceneResult]:
    """Every selected scene updated, then (on a full update) orphans removed; an interrupt
    says which scenes' new goldens are in place."""
    results: list[SceneResult] = []
    try:
        results.extend(_failure(f) for f in suite.failures if not names or f.name in names)
        for loaded in _selected(suite, names):  # one at a time: an interrupt knows what landed
            results.append(update(loaded))
        if not names and not suite.failures:
            orphans = sorted(set(golden_scenes(store)) - set(suite.names))
            results += [_remove_orphan(store, orphan) for orphan in orphans]
    except UpdateInterrupted as exc:
        raise UpdateInterrupted(_written(results) + exc.updated) from None
    except KeyboardInterrupt:
        raise UpdateInterrupted(_written(results)) from None
    return results


def _written(results: list[SceneResult]) -> tuple[str, ...]:
    return tuple(r.scene for r in results if r.written)


def _remove_orphan(store: GoldenStore, orphan: str) -> SceneResult:
    try:
        removal = remove_scene(store, orphan)
    except KeyboardInterrupt:
        gone = not store.scene_dir(orphan).exists()
        raise UpdateInterrupted((f"{orphan} (removed)",) if gone else ()) from None
    if removal.refused:
        note = f"scene script is gone; {removal.refused}"
        return SceneResult(scene=orphan, script="", notes=(note,))
    notes = ["scene script is gone; its goldens were removed"]
    if removal.kept:
        notes.append(f"left alone, not named by its manifest: {', '.join(removal.kept)}")
    return SceneResult(
        scene=orphan, script="", written=True, removed=removal.removed, notes=tuple(notes)
    )


def _run(
    suite: Suite, names: list[str], run_scene: Callable[[LoadedScene], SceneResult]
) -> tuple[SceneResult, ...]:
    """Scripts that failed to load, as errors, then each selected scene run in turn."""
    failed = [_failure(f) for f in suite.failures if not names or f.name in names]
    return (*failed, *(run_scene(loaded) for loaded in _selected(suite, names)))


def _selected(suite: Suite, names: list[str]) -> list[LoadedScene]:
    return [s for s in suite.scenes if not names or s.scene.name in names]


def _failure(failure: LoadFailure) -> SceneResult:
    return SceneResult(scene=failure.name, script=str(failure.script), error=failure.message)


def _provenance(suite: Suite, names: list[str], renderer: Renderer) -> Provenance | None:
    """The renderer's provenance, read only if some scene was rendered."""
    return renderer.provenance if _selected(suite, names) else None


# ------------------------------------------------- update, rendered elsewhere (-j N)
@dataclass(frozen=True, kw_only=True)
class PrimaryRender:
    """What ``update`` keeps of a rendered frame: its primary image, inputs and audit, or
    its error.  Made where the renderer is (a worker: the audit renders), staged by the
    one process that writes goldens (:func:`stage_frame`)."""

    frame: str
    image: RenderedImage | None
    inputs: dict[str, Any]
    audit: FrameAudit | None = None
    error: str = ""


def primary_render(rendered: RenderedFrame, scene: Scene, renderer: Renderer) -> PrimaryRender:
    name = rendered.frame.name
    if rendered.error:
        return PrimaryRender(frame=name, image=None, inputs={}, error=rendered.error)
    try:
        inputs = rendered.frame.inputs()
    except Exception as exc:  # the inputs are the script's: its frame's error
        return PrimaryRender(
            frame=name, image=None, inputs={}, error=f"{scene.name}/{name}: inputs: {exc!r}"
        )
    primary = rendered.frame.representations[0]
    image = rendered.images[primary]
    return PrimaryRender(
        frame=name,
        image=image,
        inputs=inputs,
        audit=audit_frame(scene, rendered.frame, rendered.transforms[primary], image, renderer),
    )


def stage_frame(staging: SceneUpdate, scene: Scene, render: PrimaryRender) -> FrameResult:
    """Stage a frame's new golden as :func:`update_scene` does: refused by its audit, its
    files' problem its error, a change measured against the golden it replaces."""
    result = FrameResult(
        scene=scene.name,
        frame=render.frame,
        status=Status.ERROR,
        tolerance=scene.tolerance,
        message=render.error,
    )
    if render.image is None or render.audit is None:
        return result
    if render.audit.refused:
        return replace(result, status=Status.FAIL, message=render.audit.refusal())
    try:
        change = staging.add(render.frame, render.image, render.inputs, render.audit.to_manifest())
    except HarnessError as exc:
        return replace(result, message=f"{result.label}: {exc}")
    metrics = None
    if change == UpdateOutcome.CHANGED:
        metrics = against_old_golden(
            staging.store, scene.name, render.frame, render.image, scene.tolerance
        )
    return replace(result, status=Status.PASS, update=change, metrics=metrics)


def finish_update(staging: SceneUpdate, outcome: SceneResult) -> SceneResult:
    """Swap the staged goldens in if every frame rendered and every check held, else discard
    (the end of :func:`update_scene`, for a scene whose frames were rendered elsewhere)."""
    if outcome.failed:
        staging.discard()
        return not_written(outcome)
    try:
        removed = staging.commit()
    except HarnessError as exc:
        staging.discard()
        return replace(outcome, error=f"goldens not written: {exc}")
    if staging.kept:
        note = f"left alone, not named by a manifest: {', '.join(staging.kept)}"
        outcome = replace(outcome, notes=(*outcome.notes, note))
    return replace(outcome, written=True, removed=removed)


def not_written(outcome: SceneResult) -> SceneResult:
    """A scene whose goldens were not written: nothing was added or changed, and why."""
    note = "goldens not written: every frame must render, pass the audit, and every check must hold"
    kept = tuple(replace(f, update=None) for f in outcome.frames)
    return replace(outcome, frames=kept, notes=(*outcome.notes, note))


def remove_orphans(store: GoldenStore, scenes: list[str]) -> tuple[SceneResult, ...]:
    """A full update removes the goldens of scenes whose scripts are gone."""
    return tuple(
        _remove_orphan(store, orphan) for orphan in sorted(set(golden_scenes(store)) - set(scenes))
    )

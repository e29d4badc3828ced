"""The main job: render every frame of a scene, judge it, and check what must agree.

``check`` compares each frame's primary image with its golden (the goldens
and the rule :func:`~harness.variants.choose` picks) and evaluates the
scene's checks (:class:`~harness.checkbook.CheckBook`); ``update`` renders
the same way, audits every frame (:mod:`harness.audit`) and, only if every
frame rendered and passed the audit and every check held, swaps in the new
goldens.  Both walk the scene one frame at a time.  The
renderer is handed in (:class:`~harness.render.Renderer`): the runner never
starts OpenGL itself.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from harness.audit import audit_frame, warning_notes
from harness.checkbook import CheckBook
from harness.compare import Metrics, Tolerance, compare, compute_metrics
from harness.cross_backend import CrossRasterizerRule, compare_across
from harness.errors import GoldenError
from harness.evidence import EvidenceFolder
from harness.explain import explain_failure
from harness.golden import (
    GoldenStore,
    Manifest,
    SceneUpdate,
    UpdateOutcome,
    golden_scenes,
    remove_scene,
)
from harness.image import RenderedImage
from harness.invocation import AS_INSTALLED, Invocation
from harness.loader import LoadedScene, LoadFailure, Suite
from harness.provenance import Provenance
from harness.render import RenderedFrame, Renderer, render_frames
from harness.results import (
    CheckResult,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
)
from harness.scene import Scene
from harness.selection import Selection, needed_part
from harness.variants import choose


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
) -> FrameResult:
    """The frame's primary image against its golden, by the strict rule or by ``rule``
    (:mod:`harness.cross_backend`, for goldens another rasteriser made).

    A failing or missing frame keeps its render as evidence.  With the
    ``renderer`` at hand, a failing frame is rendered once more: if the two
    renders differ, the renderer is not deterministic and the frame is
    ``flaky`` (still a failure) rather than a regression; and it is explained
    (:mod:`harness.explain`) by segmenting it.  ``hints`` spells the commands
    the result suggests.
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
    if store.fast_match(manifest, scene.name, frame.name, image):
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
        )
    return replace(
        failed,
        status=status,
        message=message,
        metrics=comparison.metrics,
        evidence=replace(failed.evidence, golden=paths.color, golden_depth=paths.depth),
        explanation=explanation,
    )


def check_scene(
    scene: Scene,
    script: Path,
    store: GoldenStore,
    renderer: Renderer,
    evidence: EvidenceFolder | None,
    *,
    hints: Invocation = AS_INSTALLED,
) -> SceneResult:
    """Judge every frame of ``scene`` against its golden and evaluate its checks."""
    judging = choose(store, scene.name, renderer.backend)
    notes, store, manifest = list(judging.notes), judging.store, judging.manifest
    if judging.problem:
        notes.append(f"{judging.problem}; regenerate with: {hints.command('update', scene.name)}")
    frames: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(scene, evidence)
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
            )
        )
        checks.extend(book.add(rendered))
    if manifest is not None and any(f.status == Status.FAIL for f in frames):
        made_by = Provenance.from_dict(manifest.provenance)
        differences = renderer.provenance.differences(made_by)
        if differences:
            notes.append("goldens were made elsewhere: " + "; ".join(differences))
            frames = [_made_elsewhere(f, tuple(differences)) for f in frames]
    return SceneResult(
        scene=scene.name,
        script=str(script),
        frames=tuple(frames),
        checks=tuple(checks),
        notes=tuple(notes),
        description=scene.description,
        exempt=dict(scene.exempt),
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
    """
    rendered_scene = scene if frames is None else needed_part(scene, frames)
    staging = SceneUpdate(
        store, scene.name, scene.tolerance, renderer.provenance, keep_others=frames is not None
    )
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
                    frame = rendered.frame
                    change = staging.add(frame.name, image, frame.inputs(), audit.to_manifest())
                    metrics = None
                    if change == UpdateOutcome.CHANGED:
                        metrics = against_old_golden(
                            store, scene.name, frame.name, image, scene.tolerance
                        )
                    result = replace(result, status=Status.PASS, update=change, metrics=metrics)
            results.append(result)
        outcome = SceneResult(
            scene=scene.name,
            script=str(script),
            frames=tuple(results),
            checks=tuple(checks),
            description=scene.description,
            notes=warning_notes(scene),
            exempt=dict(scene.exempt),
        )
        if outcome.failed:
            staging.discard()
            note = (
                "goldens not written: every frame must render, pass the audit, "
                "and every check must hold"
            )
            kept = tuple(replace(f, update=None) for f in results)  # nothing was added or changed
            return replace(outcome, frames=kept, notes=(*outcome.notes, note))
        removed = staging.commit()
    except BaseException:
        staging.discard()
        raise
    return replace(outcome, written=True, removed=removed)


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
) -> RunResult:
    """``check`` of the scenes named (all when ``names`` is empty)."""
    results = _run(
        suite,
        names,
        lambda s: check_scene(s.scene, s.script, store, renderer, evidence, hints=hints),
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
    """

    def update(loaded: LoadedScene) -> SceneResult:
        frames = selection.named(loaded.scene.name) if selection else None
        return update_scene(loaded.scene, loaded.script, store, renderer, frames=frames)

    results = _run(suite, names, update)
    if not names and not suite.failures:
        for orphan in sorted(set(golden_scenes(store)) - set(suite.names)):
            results += (
                SceneResult(
                    scene=orphan,
                    script="",
                    written=True,
                    removed=remove_scene(store, orphan),
                    notes=("scene script is gone; its goldens were removed",),
                ),
            )
    return RunResult(
        command="update", scenes=results, provenance=_provenance(suite, names, renderer)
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

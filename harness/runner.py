"""The main job: render every frame of a scene, judge it, and check what must agree.

``check`` compares each frame's primary image with its golden and evaluates
the scene's checks (:class:`~harness.checkbook.CheckBook`); ``update``
renders the same way and, only if every frame rendered and every check held,
swaps in the new goldens.  Both walk the scene one frame at a time.  The
renderer is handed in (:class:`~harness.render.Renderer`): the runner never
starts OpenGL itself.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from harness.checkbook import CheckBook
from harness.compare import compare
from harness.errors import GoldenError
from harness.evidence import EvidenceFolder
from harness.golden import GoldenStore, Manifest, SceneUpdate, golden_scenes, remove_scene
from harness.image import RenderedImage
from harness.loader import LoadedScene, LoadFailure, Suite
from harness.provenance import Provenance
from harness.render import RenderedFrame, Renderer, render_frames
from harness.results import (
    CheckResult,
    Evidence,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
)
from harness.scene import Scene


def judge_frame(
    scene: Scene,
    rendered: RenderedFrame,
    store: GoldenStore,
    manifest: Manifest | None,
    evidence: EvidenceFolder | None,
) -> FrameResult:
    """The frame's primary image against its golden."""
    frame = rendered.frame
    result = FrameResult(  # a failure until shown otherwise
        scene=scene.name, frame=frame.name, status=Status.ERROR, tolerance=scene.tolerance
    )
    if rendered.error:
        return replace(result, message=rendered.error)
    image = rendered.images[frame.representations[0]]
    if store.fast_match(manifest, scene.name, frame.name, image):
        return replace(result, status=Status.PASS, fast_path=True)

    def keep(golden: RenderedImage | None) -> Evidence:
        if evidence is None:
            return Evidence()
        return evidence.frame(scene.name, frame.name, image, golden, scene.tolerance)

    paths = store.paths(scene.name, frame.name)
    if not paths.color.exists():
        found = keep(None)
        return replace(
            result,
            status=Status.MISSING,
            message=f"no golden {paths.color}; create it with: harness update {scene.name}",
            evidence=found,
        )
    try:
        golden = store.load(scene.name, frame.name, scene.size)
    except GoldenError as exc:
        return replace(result, message=f"{exc}; regenerate with: harness update {scene.name}")
    comparison = compare(image, golden, scene.tolerance)
    if comparison.passed:
        return replace(result, status=Status.PASS, metrics=comparison.metrics)
    found = keep(golden)
    return replace(
        result,
        status=Status.FAIL,
        message="; ".join(comparison.reasons),
        metrics=comparison.metrics,
        evidence=Evidence(golden=paths.color, actual=found.actual, diff=found.diff),
    )


def check_scene(
    scene: Scene,
    script: Path,
    store: GoldenStore,
    renderer: Renderer,
    evidence: EvidenceFolder | None,
) -> SceneResult:
    """Judge every frame of ``scene`` against its golden and evaluate its checks."""
    notes: list[str] = []
    try:
        manifest = store.manifest(scene.name)
    except GoldenError as exc:
        manifest = None
        notes.append(str(exc))
    frames: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(scene, evidence)
    for rendered in render_frames(scene, renderer):
        frames.append(judge_frame(scene, rendered, store, manifest, evidence))
        checks.extend(book.add(rendered))
    if manifest is not None and any(f.status == Status.FAIL for f in frames):
        made_by = Provenance.from_dict(manifest.provenance)
        differences = renderer.provenance.differences(made_by)
        if differences:
            notes.append("goldens were made elsewhere: " + "; ".join(differences))
    return SceneResult(
        scene=scene.name,
        script=str(script),
        frames=tuple(frames),
        checks=tuple(checks),
        notes=tuple(notes),
        description=scene.description,
    )


def update_scene(scene: Scene, script: Path, store: GoldenStore, renderer: Renderer) -> SceneResult:
    """Render, check agreement, and swap in new goldens only if everything held."""
    staging = SceneUpdate(store, scene.name, scene.tolerance, renderer.provenance)
    frames: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(scene, None)
    try:
        for rendered in render_frames(scene, renderer):
            checks.extend(book.add(rendered))
            result = FrameResult(
                scene=scene.name,
                frame=rendered.frame.name,
                status=Status.ERROR,
                tolerance=scene.tolerance,
                message=rendered.error,
            )
            if not rendered.error:
                image = rendered.images[rendered.frame.representations[0]]
                change = staging.add(rendered.frame.name, image, rendered.frame.inputs())
                result = replace(result, status=Status.PASS, update=change)
            frames.append(result)
        outcome = SceneResult(
            scene=scene.name,
            script=str(script),
            frames=tuple(frames),
            checks=tuple(checks),
            description=scene.description,
        )
        if outcome.failed:
            staging.discard()
            note = "goldens not written: every frame must render and every check must hold"
            kept = tuple(replace(f, update=None) for f in frames)  # nothing was added or changed
            return replace(outcome, frames=kept, notes=(note,))
        removed = staging.commit()
    except BaseException:
        staging.discard()
        raise
    return replace(outcome, written=True, removed=removed)


def run_check(
    suite: Suite,
    names: list[str],
    store: GoldenStore,
    renderer: Renderer,
    evidence: EvidenceFolder | None,
) -> RunResult:
    """``check`` of the scenes named (all when ``names`` is empty)."""
    results = _run(
        suite, names, lambda s: check_scene(s.scene, s.script, store, renderer, evidence)
    )
    return RunResult(
        command="check", scenes=results, provenance=_provenance(suite, names, renderer)
    )


def run_update(suite: Suite, names: list[str], store: GoldenStore, renderer: Renderer) -> RunResult:
    """``update`` of the scenes named; a full update also removes goldens of scenes now gone."""
    results = _run(suite, names, lambda s: update_scene(s.scene, s.script, store, renderer))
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

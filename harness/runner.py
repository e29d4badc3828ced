"""The main job: render every frame of a scene, judge it, and check what must agree.

``check`` compares each frame's primary image with its golden and evaluates
the scene's checks; ``update`` renders the same way and, only if every frame
rendered and every check held, swaps in the new goldens.  Both walk the
scene one frame at a time and drop each image as soon as no pending check
needs it, so memory does not grow with the number of frames.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from harness import matrices
from harness._arrays import FloatArray
from harness.compare import compare
from harness.errors import GoldenError
from harness.evidence import EvidenceFolder
from harness.frames import Frame
from harness.golden import GoldenStore, Manifest, SceneUpdate, golden_scenes, remove_scene
from harness.image import RenderedImage
from harness.loader import LoadedScene, LoadFailure, Suite
from harness.provenance import Provenance
from harness.render import Renderer, renderer
from harness.results import (
    CheckResult,
    Evidence,
    FrameResult,
    RunResult,
    SceneResult,
    Status,
    UpdateCounts,
)
from harness.scene import Expect, ImageRef, ResolvedCheck, Scene


@dataclass(frozen=True, kw_only=True)
class RenderedFrame:
    """A frame's images and the ``4×4`` poses they were rendered from, by representation."""

    frame: Frame
    images: dict[str, RenderedImage]
    poses: dict[str, FloatArray] = field(default_factory=dict)
    error: str = ""


def render_frames(scene: Scene, backend: str) -> Iterator[RenderedFrame]:
    """Each frame rendered from every representation, or the reason it could not be."""
    width, height = scene.size
    gl = renderer(width, height, backend)
    for frame in scene.frames:
        try:
            poses = frame.poses()
            for name, pose in poses.items():
                if not np.all(np.isfinite(pose)):
                    raise ValueError(f"representation {name!r} gives a non-finite pose")
        except (ValueError, TypeError, ArithmeticError) as exc:  # NaN, zero axis, bad input
            yield RenderedFrame(frame=frame, images={}, error=f"{scene.name}/{frame.name}: {exc}")
            continue
        yield RenderedFrame(
            frame=frame,
            images={name: gl.render(pose, frame.pivot) for name, pose in poses.items()},
            poses=poses,
        )


class CheckBook:
    """Evaluates a scene's checks as soon as both of their frames have been rendered."""

    def __init__(self, scene: Scene, evidence: EvidenceFolder | None) -> None:
        self.scene, self.evidence = scene, evidence
        order = {frame.name: index for index, frame in enumerate(scene.frames)}
        # each check is due once the later of its two frames has been rendered
        self.due: dict[str, list[ResolvedCheck]] = {}
        for check in scene.resolved_checks:
            later = max(check.first.frame, check.second.frame, key=order.__getitem__)
            self.due.setdefault(later, []).append(check)
        self.uses: Counter[ImageRef] = Counter(
            r for c in scene.resolved_checks for r in (c.first, c.second)
        )
        self.images: dict[ImageRef, RenderedImage] = {}
        self.poses: dict[ImageRef, FloatArray] = {}
        self.done: dict[str, str] = {}  # frame -> error ("" when it rendered)

    def add(self, rendered: RenderedFrame) -> list[CheckResult]:
        name = rendered.frame.name
        self.done[name] = rendered.error
        for representation, image in rendered.images.items():
            ref = ImageRef(name, representation)
            if self.uses[ref]:
                self.images[ref] = image
                self.poses[ref] = rendered.poses[representation]
        results = []
        for check in self.due.pop(name, []):
            results.append(self._evaluate(check))
            for ref in (check.first, check.second):
                self.uses[ref] -= 1
                if not self.uses[ref]:
                    self.images.pop(ref, None)
                    self.poses.pop(ref, None)
        return results

    def _evaluate(self, check: ResolvedCheck) -> CheckResult:
        tolerance = self.scene.agreement_tolerance
        result = CheckResult(  # a failure until shown otherwise
            scene=self.scene.name,
            first=str(check.first),
            second=str(check.second),
            expect=str(check.expect),
            status=Status.ERROR,
            tolerance=tolerance,
        )
        broken = [self.done[r.frame] for r in (check.first, check.second) if self.done[r.frame]]
        if broken:
            return replace(result, message=f"not rendered: {broken[0]}")
        first, second = self.images[check.first], self.images[check.second]
        result = replace(result, rotation_gap_deg=_rotation_gap_deg(self.poses, check))
        identical = first.same_pixels(second)
        if identical and check.expect == Expect.AGREE:
            return replace(result, status=Status.PASS, identical=True)
        comparison = compare(second, first, tolerance)
        status = {
            Expect.AGREE: Status.PASS if comparison.passed else Status.FAIL,
            Expect.DIFFER: Status.FAIL if comparison.passed else Status.PASS,
            Expect.MEASURE: Status.MEASURED,
        }[check.expect]
        message = {
            Expect.AGREE: "; ".join(comparison.reasons),
            Expect.DIFFER: "render alike, but must differ" if comparison.passed else "",
            Expect.MEASURE: "",
        }[check.expect]
        evidence = Evidence()
        if status == Status.FAIL and self.evidence is not None:
            name = f"{_file_label(check.first)}__vs__{_file_label(check.second)}"
            evidence = self.evidence.frame(self.scene.name, name, second, first, tolerance)
        return replace(
            result,
            status=status,
            message=message,
            identical=identical,
            metrics=comparison.metrics,
            evidence=evidence,
        )


def _rotation_gap_deg(poses: dict[ImageRef, FloatArray], check: ResolvedCheck) -> float:
    """The angle, in degrees, of the rotation taking one pose's orientation to the other's."""
    first, second = poses[check.first][:3, :3], poses[check.second][:3, :3]
    _, angle = matrices.axis_angle_from_matrix(first.T @ second)
    return float(np.rad2deg(angle))


def _file_label(ref: ImageRef) -> str:
    return f"{ref.frame}.{ref.representation}"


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
    scene: Scene, script: Path, store: GoldenStore, backend: str, evidence: EvidenceFolder | None
) -> SceneResult:
    notes: list[str] = []
    try:
        manifest = store.manifest(scene.name)
    except GoldenError as exc:
        manifest = None
        notes.append(str(exc))
    frames: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(scene, evidence)
    for rendered in render_frames(scene, backend):
        frames.append(judge_frame(scene, rendered, store, manifest, evidence))
        checks.extend(book.add(rendered))
    if manifest is not None and any(f.status == Status.FAIL for f in frames):
        made_by = Provenance.from_dict(manifest.provenance)
        differences = _provenance(scene, backend).differences(made_by)
        if differences:
            notes.append("goldens were made elsewhere: " + "; ".join(differences))
    return SceneResult(
        scene=scene.name,
        script=str(script),
        frames=tuple(frames),
        checks=tuple(checks),
        notes=tuple(notes),
    )


def update_scene(scene: Scene, script: Path, store: GoldenStore, backend: str) -> SceneResult:
    """Render, check agreement, and swap in new goldens only if everything held."""
    staging = SceneUpdate(store, scene.name, scene.tolerance, _provenance(scene, backend))
    frames: list[FrameResult] = []
    checks: list[CheckResult] = []
    book = CheckBook(scene, None)
    try:
        for rendered in render_frames(scene, backend):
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
                result = replace(result, status=Status.PASS, message=change)
            frames.append(result)
        outcome = SceneResult(
            scene=scene.name, script=str(script), frames=tuple(frames), checks=tuple(checks)
        )
        if outcome.failed:
            staging.discard()
            note = "goldens not written: every frame must render and every check must hold"
            return replace(outcome, notes=(note,))
        counts = staging.commit()
    except BaseException:
        staging.discard()
        raise
    return replace(outcome, updated=counts)


def run_check(
    suite: Suite,
    names: list[str],
    store: GoldenStore,
    backend: str,
    evidence: EvidenceFolder | None,
) -> RunResult:
    """``check`` of the scenes named (all when ``names`` is empty)."""
    results = _run(
        suite, names, backend, lambda s: check_scene(s.scene, s.script, store, backend, evidence)
    )
    return RunResult(
        command="check", scenes=results, provenance=_any_provenance(suite, names, backend)
    )


def run_update(suite: Suite, names: list[str], store: GoldenStore, backend: str) -> RunResult:
    """``update`` of the scenes named; a full update also removes goldens of scenes now gone."""
    results = _run(suite, names, backend, lambda s: update_scene(s.scene, s.script, store, backend))
    if not names and not suite.failures:
        for orphan in sorted(set(golden_scenes(store)) - set(suite.names)):
            removed = remove_scene(store, orphan)
            results += (
                SceneResult(
                    scene=orphan,
                    script="",
                    updated=UpdateCounts(removed=removed),
                    notes=("scene script is gone; its goldens were removed",),
                ),
            )
    return RunResult(
        command="update", scenes=results, provenance=_any_provenance(suite, names, backend)
    )


def _run(
    suite: Suite, names: list[str], backend: str, run_scene: Callable[[LoadedScene], SceneResult]
) -> tuple[SceneResult, ...]:
    """Scripts that failed to load, as errors, then each selected scene run in turn."""
    failed = [_failure(f) for f in suite.failures if not names or f.name in names]
    return (*failed, *(run_scene(loaded) for loaded in _selected(suite, names)))


def _selected(suite: Suite, names: list[str]) -> list[LoadedScene]:
    return [s for s in suite.scenes if not names or s.scene.name in names]


def _failure(failure: LoadFailure) -> SceneResult:
    return SceneResult(scene=failure.name, script=str(failure.script), error=failure.message)


def _provenance(scene: Scene, backend: str) -> Provenance:
    width, height = scene.size
    gl: Renderer = renderer(width, height, backend)
    return gl.provenance


def _any_provenance(suite: Suite, names: list[str], backend: str) -> Provenance | None:
    selected = _selected(suite, names)
    return _provenance(selected[0].scene, backend) if selected else None

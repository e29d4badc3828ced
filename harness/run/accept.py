"""``accept``: promote the renders a ``check`` left in its out folder to goldens.

In: the out folder ``--from`` names (or a CI artifact's zip of it), a selection and the
golden store; out: each selected failing or missing frame's kept render written as its
golden through :class:`~harness.store.golden.SceneUpdate`, or the refusals.  Every kept
file is verified and every frame audited first, and nothing is written if anything
selected is refused (the rules, in order: ``docs/architecture.md``).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from harness.errors import GoldenError, HarnessError, ImageFileError, SceneError, UsageError
from harness.files.image_files import check_image_file, read_exr, read_png
from harness.files.zip_folder import is_zip, unpacked
from harness.judge.audit import audit_frame
from harness.render.image import RenderedImage
from harness.render.provenance import Provenance
from harness.render.renderer import Renderer
from harness.results.model import FrameResult, RunResult, SceneResult, Status
from harness.results.reader import read_results_document
from harness.run.evidence import actual_files, file_sha256
from harness.run.runner import against_old_golden
from harness.scene.loader import Suite
from harness.scene.names import check_name
from harness.scene.selection import Selection
from harness.scene.tolerance import Tolerance
from harness.store import journal
from harness.store.golden import GoldenStore, SceneUpdate
from harness.store.lock import command_line, golden_lock

RESULTS = "results.json"
PROMOTABLE = {str(Status.FAIL), str(Status.MISSING)}
BROKEN_CHECK = {str(Status.FAIL), str(Status.ERROR)}


class Refused(HarnessError):
    """A kept render cannot be promoted (the message names the file or check)."""


@dataclass(frozen=True, kw_only=True)
class Candidate:
    """A failing or missing frame of the run, with what was recorded about its render."""

    scene: str
    frame: str
    tolerance: Tolerance
    inputs: dict[str, Any]
    hashes: dict[str, str]
    color: Path
    depth: Path
    audit: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return f"{self.scene}/{self.frame}"

    def image(self) -> RenderedImage:
        """The kept render, read and checked against every recorded hash."""
        for path, key in ((self.color, "png_sha256"), (self.depth, "exr_sha256")):
            if not path.is_file():
                raise Refused(f"{path}: missing from the out folder")
            try:
                check_image_file(path)  # a Git LFS pointer is named as one
            except ImageFileError as exc:
                raise Refused(str(exc)) from None
            found = file_sha256(path)
            if found != self.hashes.get(key):
                raise Refused(
                    f"{path}: SHA-256 {found[:12]}… is not the {self.hashes.get(key, '')[:12]}… "
                    f"that {RESULTS} records"
                )
        try:
            color = read_png(self.color)
            image = RenderedImage(color=color, depth=read_exr(self.depth))
        except (ImageFileError, ValueError) as exc:
            raise Refused(str(exc)) from None
        if (image.color_sha256, image.depth_sha256) != (
            self.hashes.get("color_sha256"),
            self.hashes.get("depth_sha256"),
        ):
            raise Refused(f"{self.color}: pixels are not those {RESULTS} records")
        return image


@dataclass(frozen=True, kw_only=True)
class Plan:
    """What ``accept`` would promote, what it refuses, and what it notes."""

    provenance: Provenance
    candidates: tuple[Candidate, ...]
    refusals: tuple[str, ...]
    notes: tuple[str, ...]


@contextmanager
def opened(source: Path) -> Iterator[Path]:
    """The out folder ``--from`` names: the folder itself, or a zip of it unpacked."""
    if is_zip(source):
        with unpacked(source) as folder:
            yield folder
    else:
        yield source


def read_results(folder: Path, source: Path | None = None) -> dict[str, Any]:
    """``<folder>/results.json`` of a ``check`` run; anything else is a usage error naming it
    (or ``source``, the zip ``folder`` was unpacked from)."""
    path = folder / RESULTS
    if not path.is_file():
        raise UsageError(
            f"--from {source or folder}: no {RESULTS}; pass the --out folder of a check run"
        )
    document = read_results_document(path)
    if document["command"] != "check" or document["provenance"] is None:
        raise UsageError(f"{path}: not the results of a check run that rendered")
    return document


def plan(
    folder: Path,
    document: dict[str, Any],
    selection: Selection,
    store: GoldenStore,
    *,
    suite: Suite,
    renderer: Callable[[], Renderer],
    force: bool,
    force_hint: str,
) -> Plan:
    """Everything ``accept`` would do with the run in ``folder``, verified and audited (with
    ``renderer()``, made when a frame needs it), nothing written."""
    try:
        return _plan(
            folder,
            document,
            selection,
            store,
            suite=suite,
            renderer=renderer,
            force=force,
            force_hint=force_hint,
        )
    except (KeyError, TypeError, AttributeError) as exc:
        raise UsageError(f"{folder / RESULTS}: malformed record ({exc!r})") from None


def _plan(
    folder: Path,
    document: dict[str, Any],
    selection: Selection,
    store: GoldenStore,
    *,
    suite: Suite,
    renderer: Callable[[], Renderer],
    force: bool,
    force_hint: str,
) -> Plan:
    provenance = Provenance.from_dict(document["provenance"])
    scenes = {record["scene"]: record for record in document.get("scenes", [])}
    selection = _checked_selection(selection, scenes, folder / RESULTS)
    candidates: list[Candidate] = []
    refusals: list[str] = []
    notes: list[str] = []
    for name, record in scenes.items():
        frames = [f for f in record.get("frames", []) if selection.includes(name, f["frame"])]
        if not frames:
            continue
        promotable = []
        for frame in frames:
            label = f"{name}/{frame['frame']}"
            if frame["status"] not in PROMOTABLE:
                named = selection.named(name) or frozenset()
                if frame["status"] == Status.ERROR or frame["frame"] in named:
                    notes.append(f"{label}: {frame['status']} in that run; nothing to accept")
                continue
            broken = _broken_checks(record, frame["frame"])
            if broken:
                check, other = broken[0]
                also = (
                    f"; it compares {name}/{other} too, which no accept of {label} changes"
                    if other != frame["frame"]
                    else ""
                )
                refusals.append(
                    f"{label}: check {check} failed in that run{also}: fix the scene "
                    "(or the code), check again, then accept"
                )
                continue
            try:
                candidate = _candidate(folder, name, frame)
                candidate = _audited(candidate, candidate.image(), suite, renderer)
            except Refused as exc:
                refusals.append(f"{label}: {exc}")
                continue
            promotable.append(candidate)
        if not promotable:
            continue
        differences = _provenance_differences(store, name, provenance)
        if differences and not force:
            refusals.append(
                f"{name}: the run's renderer differs from the goldens': {'; '.join(differences)}; "
                f"promote anyway with: {force_hint}"
            )
            continue
        if differences:
            notes.append(f"{name}: promoted from another renderer: {'; '.join(differences)}")
        candidates += promotable
    return Plan(
        provenance=provenance,
        candidates=tuple(candidates),
        refusals=tuple(refusals),
        notes=tuple(notes),
    )


def promote(accepted: Plan, store: GoldenStore) -> RunResult:
    """Write the planned goldens, scene by scene, each scene atomically, holding the golden
    folder's lock as ``update`` does."""
    store.root.mkdir(parents=True, exist_ok=True)
    with golden_lock(store.root, command=command_line()):
        journal.recover(store.root)
        return _promote(accepted, store)


def _promote(accepted: Plan, store: GoldenStore) -> RunResult:
    results = []
    for scene, candidates in _by_scene(accepted.candidates):
        staging = SceneUpdate(
            store, scene, candidates[0].tolerance, accepted.provenance, keep_others=True
        )
        frames = []
        try:
            for candidate in candidates:
                image = candidate.image()
                change = staging.add(candidate.frame, image, candidate.inputs, candidate.audit)
                frames.append(
                    FrameResult(
                        scene=scene,
                        frame=candidate.frame,
                        status=Status.PASS,
                        tolerance=candidate.tolerance,
                        update=change,
                        metrics=against_old_golden(
                            store, scene, candidate.frame, image, candidate.tolerance
                        ),
                    )
                )
            removed = staging.commit()
        except BaseException:
            staging.discard()
            raise
        results.append(
            SceneResult(scene=scene, script="", frames=tuple(frames), written=True, removed=removed)
        )
    return RunResult(command="accept", scenes=tuple(results), provenance=accepted.provenance)


def _audited(
    candidate: Candidate, image: RenderedImage, suite: Suite, renderer: Callable[[], Renderer]
) -> Candidate:
    """``candidate`` with its audit record, audited as ``update`` audits a frame."""
    loaded = suite.get(candidate.scene)
    if loaded is None:
        failure = suite.failure(candidate.scene)
        why = "no script declares it"
        if failure is not None:
            why = f"its script failed to load: {failure.message}"
        raise Refused(f"cannot audit: {why}")
    scene = loaded.scene
    frame = next((f for f in scene.frames if f.name == candidate.frame), None)
    if frame is None:
        raise Refused(f"cannot audit: {loaded.script} no longer declares this frame")
    try:
        inputs, transforms = json.loads(json.dumps(frame.inputs())), frame.transforms()
    except Exception as exc:  # the inputs are the script's
        raise Refused(f"cannot audit: its inputs: {exc!r}") from None
    if inputs != candidate.inputs:
        raise Refused(
            f"cannot audit: {loaded.script} gives other inputs than that run rendered; "
            "run check again"
        )
    primary = frame.representations[0]
    audit = audit_frame(scene, frame, transforms[primary], image, renderer())
    if audit.refused:
        raise Refused(audit.refusal())
    return replace(candidate, audit=audit.to_manifest())


def _checked_selection(selection: Selection, scenes: dict[str, Any], path: Path) -> Selection:
    """The selection, its patterns expanded to the run's frames; a name the run does not
    have is a usage error naming the file."""
    for name in selection.scenes:
        if name not in scenes:
            raise UsageError(f"{path}: no scene {name!r}; it has {', '.join(scenes) or 'none'}")
    return selection.expanded(
        {name: [f["frame"] for f in record.get("frames", [])] for name, record in scenes.items()}
    )


def _broken_checks(record: dict[str, Any], frame: str) -> list[tuple[str, str]]:
    """The checks of the run that involve ``frame`` and failed or errored: each as its
    label and the other frame it compares (``frame`` itself for one of its own)."""
    broken = []
    for c in record.get("checks", []):
        first, second = c["first"].partition(":")[0], c["second"].partition(":")[0]
        if c["status"] in BROKEN_CHECK and frame in (first, second):
            other = second if first == frame else first
            broken.append((f"{c['first']} {c['expect']} {c['second']}", other))
    return broken


def _candidate(folder: Path, scene: str, frame: dict[str, Any]) -> Candidate:
    evidence = frame.get("evidence") or {}
    hashes = evidence.get("actual_hashes")
    if not isinstance(hashes, dict) or frame.get("inputs") is None:
        raise Refused(f"{RESULTS} records no kept render (run check with this harness version)")
    try:
        check_name("scene", scene)
        check_name("frame", frame["frame"])
    except SceneError as exc:
        raise Refused(f"{RESULTS} names {exc}") from None
    color, depth = actual_files(folder, scene, frame["frame"])
    try:
        tolerance = Tolerance(**frame["tolerance"])
    except (TypeError, ValueError) as exc:
        raise Refused(f"{RESULTS} records a bad tolerance: {exc}") from None
    return Candidate(
        scene=scene,
        frame=frame["frame"],
        tolerance=tolerance,
        inputs=frame["inputs"],
        hashes=hashes,
        color=color,
        depth=depth,
    )


def _provenance_differences(store: GoldenStore, scene: str, run: Provenance) -> list[str]:
    try:
        manifest = store.manifest(scene)
    except GoldenError:
        return []  # a corrupt manifest is rewritten whole, as update does
    if manifest is None:
        return []
    return run.renderer_differences(manifest.provenance)


def _by_scene(candidates: tuple[Candidate, ...]) -> Iterator[tuple[str, list[Candidate]]]:
    grouped: dict[str, list[Candidate]] = {}
    for candidate in candidates:
        grouped.setdefault(candidate.scene, []).append(candidate)
    yield from grouped.items()

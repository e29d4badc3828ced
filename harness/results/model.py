"""Typed results of a run, and the machine-readable results file built from them.

In: what a run found, as frozen dataclasses with typed fields (nothing is a message
string to be parsed back); out: :func:`run_to_json`, the document ``check`` writes
(``results.json``, a public interface: ``tests/data/results.json`` is its golden), and
:func:`summary_lines`, the run's summary, once, for the CLI, the pytest plugin and the
report.  Paths are as given on the command line.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any

from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.files.atomic import write_text_atomically
from harness.judge.compare import Metrics
from harness.judge.cross_backend import CrossRasterizerRule
from harness.judge.explain import Explanation
from harness.render.provenance import Provenance
from harness.results.labels import check_label, frame_label
from harness.scene.scene import Expect, ImageRef
from harness.scene.script_lines import declaration_line
from harness.scene.tolerance import Tolerance
from harness.store.golden import UpdateOutcome
from harness.store.orphans import Orphan

if TYPE_CHECKING:
    from harness.results.work import WorkRecord

SCHEMA_VERSION = 1


class Status(StrEnum):
    PASS = "pass"
    FAIL = "fail"
    MISSING = "missing"
    ERROR = "error"
    MEASURED = "measured"
    FLAKY = "flaky"  # failed, and a second render differed from the first


FAILING = frozenset({Status.FAIL, Status.MISSING, Status.ERROR, Status.FLAKY})


@dataclass(frozen=True, kw_only=True)
class ImageHashes:
    """SHA-256 of an image's pixels (as :class:`~harness.render.image.RenderedImage` hashes
    them) and of the PNG and EXR files written from it: what ``accept`` verifies."""

    color_sha256: str
    depth_sha256: str
    png_sha256: str
    exr_sha256: str

    def to_dict(self) -> dict[str, str]:
        return dict(vars(self))


@dataclass(frozen=True, kw_only=True)
class Evidence:
    """Files written for a person to look at; any may be absent.

    For a frame, ``golden`` and ``golden_depth`` are the golden's own files and
    ``actual``/``actual_depth`` the render, with ``actual_hashes``; for a check,
    ``golden`` is the first image (the reference) and ``actual`` the second.
    """

    golden: Path | None = None
    actual: Path | None = None
    diff: Path | None = None
    actual_depth: Path | None = None
    golden_depth: Path | None = None
    actual_hashes: ImageHashes | None = None

    def paths(self) -> dict[str, Path]:
        """The files that exist for this result, by role."""
        return {k: v for k, v in vars(self).items() if isinstance(v, Path)}

    def to_dict(self) -> dict[str, Any]:
        values: dict[str, Any] = {}
        for key, value in vars(self).items():
            if isinstance(value, ImageHashes):
                values[key] = value.to_dict()
            else:
                values[key] = None if value is None else str(value)
        return values


@dataclass(frozen=True, kw_only=True)
class FrameResult:
    """A frame's primary image judged against its golden image."""

    scene: str
    frame: str
    status: Status
    tolerance: Tolerance
    message: str = ""
    fast_path: bool = False
    metrics: Metrics | None = None
    evidence: Evidence = field(default_factory=Evidence)
    update: UpdateOutcome | None = None  # what ``update`` did with the frame's golden
    explanation: Explanation | None = None  # why a failing frame differs from its golden
    accept_command: str = ""  # promotes this frame's render to its golden
    inputs: dict[str, Any] | None = None  # the frame's inputs, kept with its render
    cross_rule: CrossRasterizerRule | None = None  # judged across rasterisers, by this rule

    @property
    def label(self) -> str:
        return frame_label(self.scene, self.frame)

    def line(self) -> str:
        """One line for a person: status, frame, metrics, why, the evidence and the hint."""
        why = "; ".join(
            part for part in (self.message, self.explanation and self.explanation.text()) if part
        )
        line = _line(self.status, self.label, [], self.metrics, why, self.evidence)
        return f"{line}  accept with: {self.accept_command}" if self.accept_command else line

    def to_dict(self) -> dict[str, Any]:
        return _record(self)


@dataclass(frozen=True, kw_only=True)
class CheckResult:
    """Two images of a scene compared as the scene declared (agree, differ or measure)."""

    scene: str
    first: ImageRef
    second: ImageRef
    expect: Expect
    status: Status
    tolerance: Tolerance
    message: str = ""
    identical: bool = False
    rotation_gap_deg: float | None = None
    metrics: Metrics | None = None
    evidence: Evidence = field(default_factory=Evidence)

    @property
    def label(self) -> str:
        return check_label(self.scene, self.first, self.expect, self.second)

    @property
    def frames(self) -> tuple[str, str]:
        """The names of the two frames compared (the same name twice within a frame)."""
        return self.first.frame, self.second.frame

    def line(self) -> str:
        """One line for a person: status, the pair, how far apart, why, and the evidence."""
        extras = []
        if self.rotation_gap_deg is not None and not self.identical:
            extras.append(f"rotation_gap={self.rotation_gap_deg:.4f}deg")
        return _line(
            self.status,
            self.label,
            extras,
            self.metrics,
            self.message,
            self.evidence,
            roles=image_roles(str(self.first), str(self.second)),
        )

    def to_dict(self) -> dict[str, Any]:
        return _record(self)


def _record(result: FrameResult | CheckResult) -> dict[str, Any]:
    """A result as JSON-ready values, field by field, in declaration order."""
    values: dict[str, Any] = {}
    for item in fields(result):
        value = getattr(result, item.name)
        if isinstance(value, StrEnum | ImageRef):
            value = str(value)
        elif isinstance(value, Metrics | Tolerance | Evidence | Explanation | CrossRasterizerRule):
            value = value.to_dict()
        values[item.name] = value
    return values


def image_roles(first: str, second: str) -> dict[str, str]:
    """A check's evidence roles named by the images they show: its ``golden`` is the
    ``first`` image and its ``actual`` the ``second`` (``a:quaternion``, ``a:matrix``);
    the same image twice is told apart by ``(first)`` and ``(second)``."""
    if first == second:
        first, second = f"{first} (first)", f"{second} (second)"
    return {
        "golden": first,
        "actual": second,
        "golden_depth": f"{first} depth",
        "actual_depth": f"{second} depth",
    }


def _line(
    status: Status,
    label: str,
    extras: list[str],
    metrics: Metrics | None,
    message: str,
    evidence: Evidence,
    *,
    roles: dict[str, str] | None = None,
) -> str:
    """The one-line form; ``roles`` renames evidence roles (a check's, by its images)."""
    parts = [f"{status.upper():<7} {label}", *extras]
    if metrics is not None:
        parts.append(metrics.summary())
    if message:
        parts.append(message)
    names = roles or {}
    parts += [f"{names.get(k, k)}={v}" for k, v in evidence.paths().items()]
    return "  ".join(parts)


@dataclass(frozen=True, kw_only=True)
class UpdateCounts:
    added: int = 0
    changed: int = 0
    unchanged: int = 0
    removed: int = 0

    @classmethod
    def of(cls, outcomes: Iterable[UpdateOutcome | None], removed: int = 0) -> UpdateCounts:
        tally = Counter(outcomes)
        return cls(
            added=tally[UpdateOutcome.ADDED],
            changed=tally[UpdateOutcome.CHANGED],
            unchanged=tally[UpdateOutcome.UNCHANGED],
            removed=removed,
        )

    def to_dict(self) -> dict[str, int]:
        return dict(vars(self))

    def __add__(self, other: UpdateCounts) -> UpdateCounts:
        return UpdateCounts(
            added=self.added + other.added,
            changed=self.changed + other.changed,
            unchanged=self.unchanged + other.unchanged,
            removed=self.removed + other.removed,
        )

    def summary(self) -> str:
        return (
            f"{self.added} added, {self.changed} changed, {self.unchanged} unchanged, "
            f"{self.removed} removed"
        )


@dataclass(frozen=True, kw_only=True)
class SceneResult:
    """Everything one scene produced; ``error`` is set when the scene could not run at all.

    For ``update``, ``written`` says whether the scene's goldens were swapped in,
    and ``removed`` names the frames whose goldens were deleted.  ``description``
    is the scene's own (:attr:`harness.scene.scene.Scene.description`), "" when the
    script did not load.  ``declared`` is how many frames the run was to judge:
    a scene with fewer frames judged has failed, whatever the frames judged
    say (no pass by omission).
    """

    scene: str
    script: str
    frames: tuple[FrameResult, ...] = ()
    checks: tuple[CheckResult, ...] = ()
    error: str = ""
    written: bool = False
    removed: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    description: str = ""
    exempt: dict[str, str] = field(default_factory=dict)  # frames the audit excuses, and why
    #: frames whose representations need not agree with their primary one, and why
    agreement_exempt: dict[str, str] = field(default_factory=dict)
    declared: int = 0

    @property
    def failed(self) -> bool:
        statuses = [f.status for f in self.frames] + [c.status for c in self.checks]
        short = len(self.frames) < self.declared
        return bool(self.error) or short or any(status in FAILING for status in statuses)

    @property
    def updated(self) -> UpdateCounts | None:
        """What ``update`` did, ``None`` when the scene's goldens were not written."""
        if not self.written:
            return None
        return UpdateCounts.of((f.update for f in self.frames), removed=len(self.removed))

    def to_dict(self) -> dict[str, Any]:
        return {
            "scene": self.scene,
            "script": self.script,
            "status": "error" if self.error else ("fail" if self.failed else "pass"),
            "error": self.error,
            "notes": list(self.notes),
            "updated": None if self.updated is None else self.updated.to_dict(),
            "removed": list(self.removed),
            "frames": [f.to_dict() for f in self.frames],
            "checks": [c.to_dict() for c in self.checks],
            "description": self.description,
            "exempt": dict(self.exempt),
            "agreement_exempt": dict(self.agreement_exempt),
            "line": declaration_line(self.script),
        }


@dataclass(frozen=True, kw_only=True)
class RunResult:
    command: str
    scenes: tuple[SceneResult, ...]
    provenance: Provenance | None
    work: WorkRecord | None = None  # what this run was given to do (shards, merge)
    orphans: tuple[Orphan, ...] = ()  # goldens no frame claims, within what the run covered
    orphans_allowed: bool = False  # --allow-orphans: they are noted, and fail nothing
    notes: tuple[str, ...] = ()  # the run's own, told first (another renderer made the goldens)

    @property
    def exit_code(self) -> int:
        failed = any(s.failed for s in self.scenes) or (self.orphans and not self.orphans_allowed)
        return EXIT_FAILED if failed else EXIT_OK

    def counts(self) -> dict[str, dict[str, int]]:
        return tally(
            [f.status for s in self.scenes for f in s.frames],
            [c.status for s in self.scenes for c in s.checks],
            [bool(s.error) for s in self.scenes],
        )


def tally(
    frames: Iterable[str], checks: Iterable[str], scene_errors: Iterable[bool]
) -> dict[str, dict[str, int]]:
    """The ``summary`` of ``results.json``: frames, checks and scenes counted by status."""
    frame_tally, check_tally, errors = Counter(frames), Counter(checks), list(scene_errors)
    return {
        "frames": {str(st): frame_tally[st] for st in Status if st != Status.MEASURED},
        "checks": {
            str(st): check_tally[st] for st in Status if st not in (Status.MISSING, Status.FLAKY)
        },
        "scenes": {"total": len(errors), "error": sum(errors)},
    }


WRITING_COMMANDS = {"update": "updated", "accept": "accepted"}


def summary_lines(run: RunResult) -> list[str]:
    """The run's closing summary.

    For ``update`` and ``accept``: every frame added, changed (with its metrics
    against the golden it replaced) and removed, a line per written scene, then
    the total.
    """
    if run.command in WRITING_COMMANDS:
        written = [s for s in run.scenes if s.updated is not None]
        total = sum((s.updated for s in written if s.updated), UpdateCounts())
        verb = WRITING_COMMANDS[run.command]
        return [
            *(line for s in written for line in change_lines(s)),
            *(f"{verb} {s.scene}: {s.updated.summary()}" for s in written if s.updated),
            f"{run.command}: {total.summary()}; "
            f"{sum(s.failed for s in run.scenes)} scenes not written",
        ]
    return [check_summary(run.command, run.counts(), orphans=len(run.orphans))]


def check_summary(command: str, counts: dict[str, dict[str, int]], *, orphans: int = 0) -> str:
    """The closing line of a ``check`` from its counts (:func:`tally`), and its orphans."""
    frames, checks = counts["frames"], counts["checks"]
    flaky = f"{frames['flaky']} flaky, " if frames["flaky"] else ""
    orphaned = f"; {orphans} orphaned golden{'s' if orphans != 1 else ''}" if orphans else ""
    return (
        f"{command}: {sum(frames.values())} frames: {frames['pass']} passed, "
        f"{frames['fail']} failed, {flaky}{frames['missing']} missing, {frames['error']} errors; "
        f"{sum(checks.values())} checks: {checks['pass']} passed, {checks['fail']} failed, "
        f"{checks['error']} errors, {checks['measured']} measured; "
        f"{counts['scenes']['error']} scene errors{orphaned}"
    )


def change_lines(scene: SceneResult) -> list[str]:
    """``ADDED``, ``CHANGED`` (with the metrics against the old golden) and ``REMOVED`` frames."""
    lines = []
    for frame in scene.frames:
        if frame.update == UpdateOutcome.ADDED:
            lines.append(f"ADDED   {frame.label}")
        elif frame.update == UpdateOutcome.CHANGED:
            against = (
                f"against the old golden: {frame.metrics.summary()}"
                if frame.metrics is not None
                else "the old golden could not be read"
            )
            lines.append(f"CHANGED {frame.label}  {against}")
    lines += [f"REMOVED {scene.scene}/{name}" for name in scene.removed]
    return lines


def run_to_json(run: RunResult) -> dict[str, Any]:
    return {
        "schema": SCHEMA_VERSION,
        "command": run.command,
        "exit_code": run.exit_code,
        "summary": run.counts(),
        "provenance": None if run.provenance is None else run.provenance.to_dict(),
        "scenes": [s.to_dict() for s in run.scenes],
        "work": None if run.work is None else run.work.to_dict(),
        "orphans": [orphan.to_dict() for orphan in run.orphans],
        "orphans_allowed": run.orphans_allowed,
    }


def write_results(run: RunResult, path: Path) -> dict[str, Any]:
    """Write ``results.json`` atomically; the document as the file holds it (what reading
    it back would give, without reading it back)."""
    text = json.dumps(run_to_json(run), indent=2) + "\n"
    write_text_atomically(path, text)
    document: dict[str, Any] = json.loads(text)
    return document

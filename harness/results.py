"""Typed results of a run, and the machine-readable results file built from them.

Every record is a frozen dataclass; :func:`run_to_json` turns a whole run
into the JSON document ``check`` writes (``results.json``), which the diff
report and other tools read.  Paths in it are as given on the command line.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path
from typing import Any

from harness.compare import Metrics, Tolerance
from harness.provenance import Provenance

SCHEMA_VERSION = 1


class Status(StrEnum):
    PASS = "pass"
    FAIL = "fail"
    MISSING = "missing"
    ERROR = "error"
    MEASURED = "measured"


FAILING = frozenset({Status.FAIL, Status.MISSING, Status.ERROR})


@dataclass(frozen=True, kw_only=True)
class Evidence:
    """Files written for a person to look at; any may be absent."""

    golden: Path | None = None
    actual: Path | None = None
    diff: Path | None = None

    def to_dict(self) -> dict[str, str | None]:
        return {k: None if v is None else str(v) for k, v in vars(self).items()}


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

    @property
    def label(self) -> str:
        return f"{self.scene}/{self.frame}"

    def line(self) -> str:
        """One line for a person: status, frame, metrics, why, and the evidence."""
        return _line(self.status, self.label, [], self.metrics, self.message, self.evidence)

    def to_dict(self) -> dict[str, Any]:
        return _record(self)


@dataclass(frozen=True, kw_only=True)
class CheckResult:
    """Two images of a scene compared as the scene declared (agree, differ or measure)."""

    scene: str
    first: str
    second: str
    expect: str
    status: Status
    tolerance: Tolerance
    message: str = ""
    identical: bool = False
    rotation_gap_deg: float | None = None
    metrics: Metrics | None = None
    evidence: Evidence = field(default_factory=Evidence)

    @property
    def label(self) -> str:
        return f"{self.scene}: {self.first} {self.expect} {self.second}"

    def line(self) -> str:
        """One line for a person: status, the pair, how far apart, why, and the evidence."""
        extras = []
        if self.rotation_gap_deg is not None and not self.identical:
            extras.append(f"rotation_gap={self.rotation_gap_deg:.4f}deg")
        return _line(self.status, self.label, extras, self.metrics, self.message, self.evidence)

    def to_dict(self) -> dict[str, Any]:
        return _record(self)


def _record(result: FrameResult | CheckResult) -> dict[str, Any]:
    """A result as JSON-ready values, field by field, in declaration order."""
    values: dict[str, Any] = {}
    for item in fields(result):
        value = getattr(result, item.name)
        if isinstance(value, Status):
            value = str(value)
        elif isinstance(value, Metrics | Tolerance | Evidence):
            value = value.to_dict()
        values[item.name] = value
    return values


def _line(
    status: Status,
    label: str,
    extras: list[str],
    metrics: Metrics | None,
    message: str,
    evidence: Evidence,
) -> str:
    parts = [f"{status.upper():<7} {label}", *extras]
    if metrics is not None:
        parts.append(metrics.summary())
    if message:
        parts.append(message)
    parts += [f"{k}={v}" for k, v in evidence.to_dict().items() if v]
    return "  ".join(parts)


@dataclass(frozen=True, kw_only=True)
class UpdateCounts:
    added: int = 0
    changed: int = 0
    unchanged: int = 0
    removed: int = 0

    def to_dict(self) -> dict[str, int]:
        return dict(vars(self))

    def __add__(self, other: UpdateCounts) -> UpdateCounts:
        return UpdateCounts(
            added=self.added + other.added,
            changed=self.changed + other.changed,
            unchanged=self.unchanged + other.unchanged,
            removed=self.removed + other.removed,
        )


@dataclass(frozen=True, kw_only=True)
class SceneResult:
    """Everything one scene produced; ``error`` is set when the scene could not run at all."""

    scene: str
    script: str
    frames: tuple[FrameResult, ...] = ()
    checks: tuple[CheckResult, ...] = ()
    error: str = ""
    updated: UpdateCounts | None = None
    notes: tuple[str, ...] = ()

    @property
    def failed(self) -> bool:
        statuses = [f.status for f in self.frames] + [c.status for c in self.checks]
        return bool(self.error) or any(status in FAILING for status in statuses)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scene": self.scene,
            "script": self.script,
            "status": "error" if self.error else ("fail" if self.failed else "pass"),
            "error": self.error,
            "notes": list(self.notes),
            "updated": None if self.updated is None else self.updated.to_dict(),
            "frames": [f.to_dict() for f in self.frames],
            "checks": [c.to_dict() for c in self.checks],
        }


@dataclass(frozen=True, kw_only=True)
class RunResult:
    command: str
    scenes: tuple[SceneResult, ...]
    provenance: Provenance | None

    @property
    def exit_code(self) -> int:
        return 1 if any(s.failed for s in self.scenes) else 0

    def counts(self) -> dict[str, dict[str, int]]:
        frames = [f for s in self.scenes for f in s.frames]
        checks = [c for s in self.scenes for c in s.checks]
        return {
            "frames": {
                str(st): sum(f.status == st for f in frames)
                for st in Status
                if st != Status.MEASURED
            },
            "checks": {
                str(st): sum(c.status == st for c in checks)
                for st in Status
                if st != Status.MISSING
            },
            "scenes": {
                "total": len(self.scenes),
                "error": sum(bool(s.error) for s in self.scenes),
            },
        }


def run_to_json(run: RunResult) -> dict[str, Any]:
    return {
        "schema": SCHEMA_VERSION,
        "command": run.command,
        "exit_code": run.exit_code,
        "summary": run.counts(),
        "provenance": None if run.provenance is None else run.provenance.to_dict(),
        "scenes": [s.to_dict() for s in run.scenes],
    }


def write_results(run: RunResult, path: Path) -> None:
    """Write ``results.json`` atomically."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(json.dumps(run_to_json(run), indent=2) + "\n", encoding="utf-8")
    temporary.replace(path)

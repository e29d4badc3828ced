"""What ``check``, ``update`` and ``merge`` print: problems as a headline with indented details.

In: a run's typed results (:func:`report_lines`) or a merged results document
(:func:`document_report_lines`); out: the lines, made in both cases from a result's
record as ``results.json`` holds it (:func:`record_problem_lines`), so that both say
the same in the same words.  A check's images are labelled by the images they are
(``a:quaternion``, ``a:matrix``), then ``diff``.
"""

from __future__ import annotations

import shlex
from collections.abc import Mapping, Sequence
from typing import Any

from harness.errors import printable
from harness.judge.compare import Metrics
from harness.results.labels import record_label
from harness.results.model import (
    FAILING,
    CheckResult,
    FrameResult,
    RunResult,
    Status,
    image_roles,
)

INDENT = " " * 8
_FAILING = frozenset(str(status) for status in FAILING)


def problem_lines(result: FrameResult | CheckResult, *, accept: bool = True) -> list[str]:
    """A failing frame or check as a headline and indented details (with its accept hint
    unless ``accept`` is false: the scene's says it)."""
    return record_problem_lines(result.to_dict(), accept=accept)


def record_problem_lines(record: Mapping[str, Any], *, accept: bool = True) -> list[str]:
    """:func:`problem_lines` of a frame's or a check's record in ``results.json``."""
    lines = [f"{str(record['status']).upper():<7} {record_label(record)}"]
    if record.get("message"):
        lines.append(INDENT + str(record["message"]))
    explanation = record.get("explanation")
    if isinstance(explanation, Mapping) and explanation.get("text"):
        lines.append(INDENT + str(explanation["text"]))
    details = []
    gap = record.get("rotation_gap_deg")
    if "first" in record and gap is not None and not record.get("identical"):
        details.append(f"rotation_gap={gap:.4f}deg")
    metrics = record.get("metrics")
    if isinstance(metrics, Mapping):
        details.append(Metrics.from_dict(metrics).summary())
    if details:
        lines.append(INDENT + "  ".join(details))
    paths = _evidence(record)
    width = max([12, *(len(label) for label in paths)])
    lines += [f"{INDENT}{label:<{width}} {path}" for label, path in paths.items()]
    if accept and record.get("accept_command"):
        lines.append(f"{INDENT}accept with: {record['accept_command']}")
    return lines


def scene_accept_command(scene: str, frames: Sequence[Mapping[str, Any]]) -> str:
    """The one command that accepts a whole scene, when every one of its frames (two or
    more) failed or is missing and has its own; ``""`` otherwise."""
    commands = [str(f.get("accept_command") or "") for f in frames]
    if len(frames) < 2 or not all(commands):
        return ""
    if any(str(f.get("status")) not in (Status.FAIL, Status.MISSING) for f in frames):
        return ""
    label = record_label(frames[0])
    words = shlex.split(commands[0])
    return shlex.join([scene if word == label else word for word in words])


def _scene_accept_note(scene: str, command: str) -> list[str]:
    if not command:
        return []
    return [f"NOTE    {printable(scene)}: every frame failed or is missing; accept them all with: "
            f"{command}"]  # fmt: skip


def _evidence(record: Mapping[str, Any]) -> dict[str, str]:
    """The record's evidence files by label: a frame's by role (``golden``, ``actual``,
    ``diff``, ``actual_depth``, ``golden_depth``), a check's by the image each shows."""
    evidence = record.get("evidence") or {}
    paths = {key: value for key, value in evidence.items() if isinstance(value, str)}
    if "first" not in record:
        return paths
    names = image_roles(str(record["first"]), str(record["second"]))
    return {names.get(key, key): path for key, path in paths.items()}


def report_lines(run: RunResult, *, verbose: bool = False, quiet: bool = False) -> list[str]:
    """Errors, failures and notes per scene, then the measured checks (``quiet``: failures only)."""
    lines: list[str] = []
    measured: list[CheckResult] = []
    for scene in run.scenes:
        if scene.error:
            lines.append(f"ERROR   {printable(scene.scene)}: {scene.error}")
        whole = scene_accept_command(scene.scene, [f.to_dict() for f in scene.frames])
        for frame in scene.frames:
            if frame.status in FAILING and frame.message != scene.error:
                lines += problem_lines(frame, accept=not whole)
        for check in scene.checks:
            if check.status in FAILING:
                lines += problem_lines(check)
            elif check.status == Status.MEASURED:
                measured.append(check)
        lines += _scene_accept_note(scene.scene, whole)
        if not quiet:
            lines += [f"NOTE    {printable(scene.scene)}: {note}" for note in scene.notes]
    if quiet:
        return lines
    if measured and verbose:
        lines += measured_table(measured)
    elif measured:
        lines.append(_measured_count(len(measured), "shown with --verbose"))
    return lines


def document_report_lines(document: Mapping[str, Any]) -> list[str]:
    """:func:`report_lines` of a ``results.json`` document (``merge`` prints its own), but
    for the measured checks: their count points at the report, which shows them."""
    lines: list[str] = []
    measured = 0
    for scene in _records(document.get("scenes")):
        name, error = printable(scene.get("scene", "")), scene.get("error") or ""
        if error:
            lines.append(f"ERROR   {name}: {error}")
        frames = _records(scene.get("frames"))
        whole = scene_accept_command(str(scene.get("scene", "")), frames)
        for frame in frames:
            if frame.get("status") in _FAILING and frame.get("message") != error:
                lines += record_problem_lines(frame, accept=not whole)
        for check in _records(scene.get("checks")):
            if check.get("status") in _FAILING:
                lines += record_problem_lines(check)
            elif check.get("status") == Status.MEASURED:
                measured += 1
        lines += _scene_accept_note(str(scene.get("scene", "")), whole)
        lines += [f"NOTE    {name}: {note}" for note in scene.get("notes") or ()]
    if measured:
        lines.append(_measured_count(measured, "shown in the report"))
    return lines


def _records(values: object) -> list[Mapping[str, Any]]:
    return [v for v in values if isinstance(v, Mapping)] if isinstance(values, list) else []


def _measured_count(count: int, where: str) -> str:
    checks = "1 measured check" if count == 1 else f"{count} measured checks"
    return f"{checks} (not judged): {where}"


def measured_table(checks: list[CheckResult]) -> list[str]:
    rows = [
        (
            f"{c.scene}: {c.first} ~ {c.second}",
            "" if c.rotation_gap_deg is None else f"{c.rotation_gap_deg:.2f}",
            "" if c.metrics is None else f"{c.metrics.differing_fraction * 100:.2f}",
            "" if c.metrics is None else f"{c.metrics.ssim:.4f}",
        )
        for c in checks
    ]
    header = ("measured", "gap°", "differ%", "ssim")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    return [
        "  ".join(
            cell.ljust(w) if i == 0 else cell.rjust(w)
            for i, (cell, w) in enumerate(zip(row, widths, strict=True))
        )
        for row in [header, *rows]
    ]

"""GitHub Actions output, written by the CLI itself when it runs in a workflow.

In: a run's results document (``results.json``, as ``check`` writes it and ``harness
merge`` merges it), so that both say the same things the same way; out: a Markdown step
summary appended to ``$GITHUB_STEP_SUMMARY`` and, under ``GITHUB_ACTIONS=true`` when
asked, an ``::error file=…,line=…::`` annotation per failure at its script's ``SCENE =``
line (what each holds, and why ``merge`` annotates nothing: ``docs/architecture.md``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from harness.judge.compare import Metrics
from harness.results.labels import record_label
from harness.results.model import FAILING, check_summary

Record = Mapping[str, Any]  # a frame's, a check's or a scene's record in results.json


def publish(
    document: Record,
    out: Path | None,
    environ: Mapping[str, str] = os.environ,
    *,
    annotate: bool = True,
) -> None:
    """Write the summary and print the annotations that ``environ`` asks for."""
    summary = environ.get("GITHUB_STEP_SUMMARY")
    if summary:
        with open(summary, "a", encoding="utf-8") as stream:
            stream.write(markdown(document, out))
    if annotate and environ.get("GITHUB_ACTIONS") == "true":
        for line in error_annotations(document):
            print(line, flush=True)


def _failing(scene: Record) -> Iterator[Record]:
    for record in [*scene["frames"], *scene["checks"]]:
        if record["status"] in FAILING:  # a Status is its string
            yield record


def markdown(document: Record, out: Path | None) -> str:
    """The step summary of ``document``; ``out`` is the folder ``accept --from`` reads."""
    command = document["command"]
    shards = document.get("shards")
    heading = f"## harness {command}"
    if shards:
        heading += f", merged from {len(shards)} shard{'s' if len(shards) > 1 else ''}"
    counts = document["summary"]
    lines = [heading, "", check_summary(command, counts), ""]
    lines += [
        "| | pass | fail | flaky | missing | error | measured |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
        "| frames | {pass} | {fail} | {flaky} | {missing} | {error} | |".format(**counts["frames"]),
        "| checks | {pass} | {fail} | | | {error} | {measured} |".format(**counts["checks"]),
        "",
    ]
    scenes = document["scenes"]
    for scene in scenes:
        if scene["error"]:
            lines.append(f"- **error** `{scene['scene']}`: {_cell(scene['error'])}")
    failures = [record for scene in scenes for record in _failing(scene)]
    if failures:
        lines += [
            "",
            "| status | what | metrics | why | accept |",
            "| --- | --- | --- | --- | --- |",
        ]
        for record in failures:
            label = record_label(record)
            measured = record["metrics"]
            metrics = "" if measured is None else Metrics.from_dict(measured).summary()
            accept = ""
            if record.get("accept_command"):
                accept = f"`{record['accept_command']}`"
            elif "frame" in record and out is not None:
                accept = f"`harness accept --from {out} {label}`"
            why = _cell(record["message"])
            lines.append(f"| {record['status']} | `{label}` | {metrics} | {why} | {accept} |")
    return "\n".join(lines) + "\n\n"


def error_annotations(document: Record) -> list[str]:
    """One ``::error`` workflow command per failing frame, check and scene of ``document``."""
    lines = []
    for scene in document["scenes"]:
        where = _location(scene)
        if scene["error"]:
            title = f"harness: {scene['scene']}"
            lines.append(f"::error {where}title={title}::{_escape(scene['error'])}")
        for record in _failing(scene):
            if record["message"] != scene["error"]:
                label = record_label(record)
                message = f"{record['status'].upper()} {label}: {record['message']}"
                lines.append(f"::error {where}title=harness: {label}::{_escape(message)}")
    return lines


def _location(scene: Record) -> str:
    """``file=scenes/x.py,line=N,`` (N: the ``SCENE =`` line), or nothing without a script."""
    if not scene["script"]:
        return ""
    return f"file={_escape_property(scene['script'])},line={scene['line']},"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _escape(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape(text).replace(":", "%3A").replace(",", "%2C")

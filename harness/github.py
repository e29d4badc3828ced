"""GitHub Actions output, written by the CLI itself when it runs in a workflow.

* ``GITHUB_STEP_SUMMARY`` set: a Markdown summary is appended to that file:
  the counts, and a table of the failures with their metrics and the command
  that accepts each (``harness accept --from OUT scene/frame``).
* ``GITHUB_ACTIONS=true``: an ``::error file=…,line=…::`` workflow command per
  failure, pointing at the scene script's ``SCENE =`` line, so the failure
  shows on the pull request's diff.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from harness.results import FAILING, CheckResult, FrameResult, RunResult, summary_lines
from harness.script_lines import declaration_line


def publish(run: RunResult, out: Path | None, environ: Mapping[str, str] = os.environ) -> None:
    """Write the summary and print the annotations that ``environ`` asks for."""
    summary = environ.get("GITHUB_STEP_SUMMARY")
    if summary:
        with open(summary, "a", encoding="utf-8") as stream:
            stream.write(markdown(run, out))
    if environ.get("GITHUB_ACTIONS") == "true":
        for line in error_annotations(run):
            print(line, flush=True)


def _failures(run: RunResult) -> list[FrameResult | CheckResult]:
    results: list[FrameResult | CheckResult] = []
    for scene in run.scenes:
        results += [f for f in scene.frames if f.status in FAILING]
        results += [c for c in scene.checks if c.status in FAILING]
    return results


def markdown(run: RunResult, out: Path | None) -> str:
    lines = [f"## harness {run.command}", "", *summary_lines(run), ""]
    counts = run.counts()
    lines += [
        "| | pass | fail | missing | error | measured |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
        "| frames | {pass} | {fail} | {missing} | {error} | |".format(**counts["frames"]),
        "| checks | {pass} | {fail} | | {error} | {measured} |".format(**counts["checks"]),
        "",
    ]
    errors = [s for s in run.scenes if s.error]
    for scene in errors:
        lines.append(f"- **error** `{scene.scene}`: {_cell(scene.error)}")
    failures = _failures(run)
    if failures:
        lines += [
            "",
            "| status | what | metrics | why | accept |",
            "| --- | --- | --- | --- | --- |",
        ]
        for result in failures:
            metrics = "" if result.metrics is None else result.metrics.summary()
            accept = ""
            if isinstance(result, FrameResult) and result.accept_command:
                accept = f"`{result.accept_command}`"
            elif isinstance(result, FrameResult) and out is not None:
                accept = f"`harness accept --from {out} {result.scene}/{result.frame}`"
            why = _cell(result.message)
            lines.append(f"| {result.status} | `{result.label}` | {metrics} | {why} | {accept} |")
    return "\n".join(lines) + "\n\n"


def error_annotations(run: RunResult) -> list[str]:
    lines = []
    for scene in run.scenes:
        where = _location(scene.script)
        if scene.error:
            lines.append(f"::error {where}title=harness: {scene.scene}::{_escape(scene.error)}")
        results: list[FrameResult | CheckResult] = [*scene.frames, *scene.checks]
        for result in results:
            if result.status in FAILING and result.message != scene.error:
                message = f"{result.status.upper()} {result.label}: {result.message}"
                lines.append(f"::error {where}title=harness: {result.label}::{_escape(message)}")
    return lines


def _location(script: str) -> str:
    """``file=scenes/x.py,line=N,`` (N: the ``SCENE =`` line), or nothing without a script."""
    if not script:
        return ""
    return f"file={_escape_property(script)},line={declaration_line(script)},"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _escape(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape(text).replace(":", "%3A").replace(",", "%2C")

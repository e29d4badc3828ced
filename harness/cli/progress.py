"""Progress of a run for people and for CI logs.

On a terminal (stderr is one), one tqdm bar on stderr counts frames as their
work units come back, with the scene being rendered beside it; tqdm is
chosen over rich because it is one small package with no dependencies of
its own and draws on stderr, so stdout stays the report.  Off a terminal, a
line per scene on stdout as it finishes, flushed, so CI logs stream (and
stderr stays for errors).  ``--quiet`` shows neither.
"""

from __future__ import annotations

import sys
from types import TracebackType
from typing import IO, Any

from harness.errors import printable
from harness.results.model import SceneResult
from harness.results.oneline import one_line
from harness.run.workers import UnitOutcome, UnitTask


class Progress:
    """Hears units and scenes finish (:func:`harness.run.dispatch.run_suite`'s callbacks)."""

    def __init__(self, frames: int, *, quiet: bool = False, stream: IO[str] | None = None) -> None:
        self.stream = stream or sys.stdout
        self.quiet = quiet
        self.bar: Any = None
        if not quiet and stream is None and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=frames, unit="frame", file=sys.stderr, leave=False)

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self.bar is not None:
            self.bar.close()

    def unit(self, task: UnitTask, outcome: UnitOutcome) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(task.scene, refresh=False)
            self.bar.update(len(task.frames))

    def note(self, text: str) -> None:
        """A note of the run's, told as soon as it is known: before any scene's line."""
        if self.quiet:
            return
        line = one_line(f"NOTE    {text}")
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=self.stream, flush=True)

    def scene(self, result: SceneResult) -> None:
        if self.quiet or self.bar is not None:
            return
        print(one_line(scene_line(result)), file=self.stream, flush=True)


def scene_line(result: SceneResult) -> str:
    """``spin: pass, 24 frames, 72 checks`` (or the scene's error)."""
    if result.error and not result.frames:
        return f"{printable(result.scene)}: error: {result.error}"
    status = result.to_dict()["status"]
    bad = sum(f.status != "pass" for f in result.frames)
    failing = f" ({bad} not passing)" if bad else ""
    counts = f"{len(result.frames)} frames{failing}, {len(result.checks)} checks"
    return f"{printable(result.scene)}: {status}, {counts}"

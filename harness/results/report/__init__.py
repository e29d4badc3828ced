"""The HTML report of one or several ``check`` runs: a page for finding and understanding a failure.

    build_report([read_results(Path("harness-out"))], Path("harness-out"))

writes ``index.html`` (with ``report.css``, ``report.js`` and the pictures it
computes beside it), or one self-contained file.  It reads nothing but the
results documents and the evidence files they name.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from harness.results.report.page import write_report
from harness.results.report.sources import ResultsFile, read_results

__all__ = ["ResultsFile", "build_report", "read_results"]


def build_report(
    files: Iterable[ResultsFile], out_dir: Path, *, self_contained: bool = False
) -> Path:
    """Write the report of ``files`` into ``out_dir``; returns the page's path."""
    return write_report(files, out_dir, self_contained=self_contained)

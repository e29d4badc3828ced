"""The results files a report is built from, and where their evidence files are now.

In: a ``results.json`` (schema 1, see :func:`harness.results.model.run_to_json`, of the
shape :mod:`harness.results.reader` declares) or its folder; out: a :class:`ResultsFile`.
A report reads only those documents and the files they name, whose paths are as
``check`` was given them: each is looked for first in the results file's own folder (so
a downloaded CI artifact works wherever it is unpacked), then at the recorded path.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True, kw_only=True)
class ResultsFile:
    """One results file, by the path the user gave, and its document."""

    path: Path
    document: dict[str, Any]

    @property
    def folder(self) -> Path:
        """The run's out folder: where the file is."""
        return self.path.parent

    def locate(self, scene: str, *candidates: str | None) -> Path | None:
        """The first candidate found: by name in ``<folder>/<scene>/``, else as recorded."""
        for recorded in candidates:
            if not recorded:
                continue
            for path in (self.folder / scene / Path(recorded).name, Path(recorded)):
                if path.is_file():
                    return path
        return None


def read_results(path: Path) -> ResultsFile:
    """Read a results file, or the ``results.json`` in a folder; one-line errors name the file
    (:func:`~harness.results.reader.read_results_document`)."""
    from harness.results.reader import read_results_document

    file = path / "results.json" if os.path.isdir(path) else path  # never raises
    document = read_results_document(file)
    return ResultsFile(path=file, document=document)

"""The results files a report is built from, and where their evidence files are now.

A report reads only ``results.json`` documents (schema 1, see
:func:`harness.results.run_to_json`) and the files they name.  Paths in a
document are as ``check`` was given them, relative to wherever it ran; the
report looks for each file first in the results file's own folder (so a
downloaded CI artifact works wherever it is unpacked), then at the recorded
path.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.errors import UsageError

SUPPORTED_SCHEMA = 1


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
    """Read a results file, or the ``results.json`` in a folder; one-line errors name the file."""
    file = path / "results.json" if path.is_dir() else path
    try:
        document = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UsageError(f"{file}: no such results file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{file}: cannot be read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise UsageError(f"{file}: not a results file (invalid JSON: {exc})") from None
    if not isinstance(document, dict) or not isinstance(document.get("scenes"), list):
        raise UsageError(f"{file}: not a results file (no list of scenes)")
    if document.get("schema") != SUPPORTED_SCHEMA:
        raise UsageError(
            f"{file}: results schema {document.get('schema')!r} is not supported "
            f"(this harness reads schema {SUPPORTED_SCHEMA})"
        )
    return ResultsFile(path=file, document=document)

"""Writing a file so that a reader sees the old contents or the new, never a mix.

Everything is first written under its *staged* name, a hidden file beside the
final one (``.staged-<name>``, keeping the extension, which is how
OpenImageIO picks the format), then renamed over it.  One name for every
staged file means that whatever a killed process left behind is found by one
pattern, :data:`STAGED_PATTERN`.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["STAGED_PATTERN", "staged_path", "write_text_atomically"]

STAGED_PREFIX = ".staged-"
STAGED_PATTERN = f"{STAGED_PREFIX}*"


def staged_path(path: Path) -> Path:
    """The hidden name ``path`` is written under before it is renamed into place."""
    return path.with_name(f"{STAGED_PREFIX}{path.name}")


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` under the staged name of ``path``, then rename it over ``path``."""
    temporary = staged_path(path)
    temporary.write_text(text, encoding="utf-8")
    temporary.replace(path)

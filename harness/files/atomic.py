"""Writing a file so that a reader sees the old contents or the new, never a mix, and so
that what was renamed into place survives a power loss.

Everything is first written under its *staged* name, a hidden file beside the
final one (``.staged-<name>``, keeping the extension, which is how
OpenImageIO picks the format), then renamed over it.  One name for every
staged file means that whatever a killed process left behind is found by one
pattern, :data:`STAGED_PATTERN`.  Git's discipline: the data is flushed with
``fsync`` before the rename, and the folder after it.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = [
    "STAGED_PATTERN",
    "fsync_file",
    "fsync_folder",
    "staged_path",
    "write_text_atomically",
]

STAGED_PREFIX = ".staged-"
STAGED_PATTERN = f"{STAGED_PREFIX}*"


def staged_path(path: Path) -> Path:
    """The hidden name ``path`` is written under before it is renamed into place."""
    return path.with_name(f"{STAGED_PREFIX}{path.name}")


def fsync_file(path: Path) -> None:
    """Flush a file's data to disk."""
    descriptor = os.open(path, os.O_RDONLY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


def fsync_folder(path: Path) -> None:
    """Flush a folder's entries (names created, renamed or removed in it) to disk."""
    try:
        descriptor = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return  # a platform without directory descriptors: nothing more can be done
    try:
        os.fsync(descriptor)
    except OSError:
        pass  # some file systems refuse fsync on folders; the rename is still atomic
    finally:
        os.close(descriptor)


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` under the staged name of ``path``, flush it, then rename it over
    ``path`` and flush the folder."""
    temporary = staged_path(path)
    with open(temporary, "w", encoding="utf-8") as stream:
        stream.write(text)
        stream.flush()
        os.fsync(stream.fileno())
    temporary.replace(path)
    fsync_folder(path.parent)

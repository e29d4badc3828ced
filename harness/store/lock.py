"""One writer at a time in a golden folder: ``golden/.harness-lock``, in the manner of git's
``index.lock``.

The lock is a file created with ``O_CREAT | O_EXCL`` (so exactly one process
can create it) holding the holder's pid, host and command line as JSON.  A
second writer polls for a short while, then refuses with one line naming the
holder.  A lock whose holder is gone (same host, pid no longer running) is
stale and is broken; the check and the break happen under ``flock`` on the
golden folder itself, so two processes that both find a stale lock cannot
break each other's fresh one.  The lock is removed when its holder leaves,
normally or by an exception; a holder killed with ``kill -9`` leaves it for
the stale-lock rule.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from harness.errors import HarnessError
from harness.files.atomic import fsync_folder

LOCK_NAME = ".harness-lock"
DEFAULT_WAIT_S = 10.0
EMPTY_LOCK_STALE_S = 30.0
_POLL_S = 0.05


class LockHeld(HarnessError):
    """Another process is writing this golden folder."""


@contextmanager
def golden_lock(root: Path, *, command: str, wait_s: float | None = None) -> Iterator[Path]:
    """Hold the golden folder's lock for the duration of the ``with`` block, waiting up to
    ``wait_s`` (default :data:`DEFAULT_WAIT_S`) for another holder to leave."""
    path = root / LOCK_NAME
    holder = {"pid": os.getpid(), "host": socket.gethostname(), "command": command}
    deadline = time.monotonic() + (DEFAULT_WAIT_S if wait_s is None else wait_s)
    while True:
        found = _try_create(root, path, holder)
        if found is None:
            break
        if time.monotonic() >= deadline:
            raise LockHeld(f"{path}: {describe(found)}; wait for it to finish, then run again")
        time.sleep(_POLL_S)
    try:
        yield path
    finally:
        path.unlink(missing_ok=True)


def describe(holder: dict[str, object]) -> str:
    """The lock's holder in words."""
    if not holder:
        return "held by a process that left no details"
    return (
        f"held by pid {holder.get('pid')} on {holder.get('host')} "
        f"({holder.get('command')}) since {holder.get('since', '?')}"
    )


def _try_create(root: Path, path: Path, holder: dict[str, object]) -> dict[str, object] | None:
    """Create the lock; ``None`` if it is now ours, else what its holder wrote."""
    with _folder_flock(root):
        found = _read(path)
        if found is not None and _stale(found, path):
            path.unlink(missing_ok=True)
        try:
            descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            return _read(path) or {}
        stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        with os.fdopen(descriptor, "w", encoding="utf-8") as stream:
            json.dump({**holder, "since": stamp}, stream)
            stream.flush()
            os.fsync(stream.fileno())
        fsync_folder(root)
        return None


def _read(path: Path) -> dict[str, object] | None:
    try:
        document = json.loads(path.read_bytes()[:4096].decode("utf-8", "replace"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}
    return document if isinstance(document, dict) else {}


def _stale(holder: dict[str, object], path: Path) -> bool:
    """The lock was taken on this host by a process that is no longer running (or left
    no details, long ago: it was killed between creating the file and writing it)."""
    if not holder:
        try:
            return time.time() - path.stat().st_mtime > EMPTY_LOCK_STALE_S
        except OSError:
            return False
    pid = holder.get("pid")
    if holder.get("host") != socket.gethostname() or not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False  # it runs, as another user
    return False


@contextmanager
def _folder_flock(root: Path) -> Iterator[None]:
    descriptor = os.open(root, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX)
        yield
    finally:
        os.close(descriptor)


def command_line() -> str:
    """This process's command line, for the lock's holder details."""
    return " ".join(["harness", *sys.argv[1:]])[:200]

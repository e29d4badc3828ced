"""One writer at a time in a golden folder: ``golden/.harness-lock``.

The lock is a ``flock`` on that file (:class:`filelock.FileLock`), which the kernel
releases when its holder exits or is killed, so no lock outlives its holder.  The holder
writes its pid, host, command and start time into the file, so a second writer that has
waited ``wait_s`` refuses in one line naming it.  How the file comes and goes:
``docs/internals.md``, "How a scene folder is swapped".
"""

from __future__ import annotations

import json
import os
import socket
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from filelock import FileLock, Timeout

from harness.errors import HarnessError

LOCK_NAME = ".harness-lock"
DEFAULT_WAIT_S = 10.0


class LockHeld(HarnessError):
    """Another process is writing this golden folder."""


@contextmanager
def golden_lock(root: Path, *, command: str, wait_s: float | None = None) -> Iterator[Path]:
    """Hold the golden folder's lock for the duration of the ``with`` block, waiting up to
    ``wait_s`` (default :data:`DEFAULT_WAIT_S`) for another holder to leave."""
    path = root / LOCK_NAME

    def sign(descriptor: int) -> None:
        stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        holder = {"pid": os.getpid(), "host": socket.gethostname(), "command": command}
        os.ftruncate(descriptor, 0)
        os.pwrite(descriptor, json.dumps({**holder, "since": stamp}).encode(), 0)

    lock = FileLock(path, timeout=DEFAULT_WAIT_S if wait_s is None else wait_s, on_acquired=sign)
    try:
        lock.acquire()
    except Timeout:
        message = f"{path}: {describe(_read(path))}; wait for it to finish, then run again"
        raise LockHeld(message) from None
    try:
        yield path
    finally:
        path.unlink(missing_ok=True)  # the work is done: whoever makes the file anew overlaps none
        lock.release()


def describe(holder: dict[str, object]) -> str:
    """The lock's holder in words."""
    if not holder:
        return "held by a process that left no details"
    return (
        f"held by pid {holder.get('pid')} on {holder.get('host')} "
        f"({holder.get('command')}) since {holder.get('since', '?')}"
    )


def _read(path: Path) -> dict[str, object]:
    try:
        with open(path, "rb") as stream:
            document = json.loads(stream.read(4096).decode("utf-8", "replace"))
    except (OSError, ValueError):
        return {}
    return document if isinstance(document, dict) else {}


def command_line() -> str:
    """This process's command line, for the lock's holder details."""
    return " ".join(["harness", *sys.argv[1:]])[:200]

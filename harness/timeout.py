"""A time limit on a piece of work (``--timeout``), enforced in the process that does it.

:func:`deadline` raises :class:`WorkTimedOut` in the main thread when the time
is up (``SIGALRM``), which stops a scene script stuck in Python or a render
loop.  The commands render in a child process
(:mod:`harness.render.render_process`): the signal stops the wait for a render, and
the child is killed.  A ``-j N`` worker also arms :mod:`faulthandler`'s watchdog a
little later: it ends the worker even when it hangs inside native code, and the pool
reports that unit as timed out.
"""

from __future__ import annotations

import faulthandler
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

DEFAULT_TIMEOUT = 600.0
NATIVE_GRACE = 10.0  # seconds after the deadline before a worker stuck in native code is ended


class WorkTimedOut(BaseException):
    """The time limit passed.  A BaseException, so that a script's ``except Exception``
    cannot swallow it."""


@contextmanager
def deadline(seconds: float | None, what: str, *, end_process: bool = False) -> Iterator[None]:
    """Raise :class:`WorkTimedOut` naming ``what`` if the block runs past ``seconds``.

    Without effect outside the main thread (signals are delivered there only).
    With ``end_process`` the process also exits ``NATIVE_GRACE`` seconds after
    the deadline, even if it is stuck in native code.
    """
    if not seconds or threading.current_thread() is not threading.main_thread():
        yield
        return

    def expire(signum: int, frame: FrameType | None) -> None:
        raise WorkTimedOut(f"{what}: timed out after {seconds:g} s (--timeout)")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    if end_process:
        faulthandler.dump_traceback_later(seconds + NATIVE_GRACE, exit=True, file=sys.stderr)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if end_process:
            faulthandler.cancel_dump_traceback_later()

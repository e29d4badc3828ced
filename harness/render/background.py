"""One thread beside the render loop, for byte work: hashing pixels, encoding and writing
evidence pictures.

Rendering keeps one core of llvmpipe's busy at a time and leaves the other
mostly idle (the bare render loop of ``benchmarks/bare_render.py`` uses
about 1.06 cores of two).  The work given to this thread runs almost wholly
in C that lets go of Python's lock (hashlib, zlib, numpy's loops on whole
images, file writes), so it overlaps the renders instead of following them,
and the render loop, which needs that lock between its OpenGL calls, is not
held up.  Python-heavy work (the checks' verdicts, the metrics) stays on the
main thread: sharing the lock with it would slow the loop down.

What is submitted here must be finished before its results are read or the
process ends: a job's ``Future.result()`` waits for it, and the evidence
folder waits for all of its own (:meth:`~harness.run.evidence.EvidenceFolder.finish`).
A job's exception is raised where its result is asked for.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")


def submit(work: Callable[[], T]) -> Future[T]:
    """Run ``work`` on the byte thread, after every job submitted before it."""
    return _thread().submit(work)


@functools.cache
def _thread() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix="harness-bytes")

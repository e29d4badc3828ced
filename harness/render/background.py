"""One thread beside the render loop, for byte work: hashing pixels, encoding and writing
evidence pictures.

In: work that runs almost wholly in C that lets go of Python's lock (hashlib, zlib,
numpy's loops on whole images, file writes), so that it overlaps the renders; out: a
:class:`~concurrent.futures.Future` per job, whose ``result()`` waits for it and raises
its exception.  Python-heavy work stays on the main thread.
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

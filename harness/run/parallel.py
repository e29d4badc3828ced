"""Tasks run by worker processes (``-j N``), surviving a worker that dies.

In: the tasks (:class:`~harness.run.workers.UnitTask`) and a worker count; out: each
task's :class:`~harness.run.workers.UnitOutcome`, handed to ``on_done`` in completion
order (callers put them back in declared order).  A task that kills its worker again
when retried alone gets ``on_failure``'s outcome, and the rest of the run goes on.
Workers are forked from multiprocessing's fork server, which makes no OpenGL context.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver
import os
import queue
import time
from collections import Counter
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from harness.render.backend import select_backend
from harness.render.heap import keep_freed_memory
from harness.run.workers import UnitOutcome, UnitTask, failed_unit, run_unit
from harness.timeout import NATIVE_GRACE

OnDone = Callable[[UnitTask, UnitOutcome], None]
OnFailure = Callable[[UnitTask, str], UnitOutcome]

_STARTED: Any = None  # in a worker: the queue it announces each task's start on
_FORK_SERVER_BACKEND: str | None = None  # the backend the fork server imported OpenGL for
#: What a worker imports, imported once by the fork server: no OpenGL context is made.
PRELOADED = ["pyrender", "harness.run.workers"]


def run_in_workers(
    tasks: Sequence[UnitTask], jobs: int, on_done: OnDone, on_failure: OnFailure
) -> None:
    """Run ``tasks`` in ``jobs`` spawned workers; a task whose worker dies gets ``on_failure``."""
    remaining = list(tasks)
    strikes: Counter[str] = Counter()
    while remaining:
        suspects, remaining = _pass(remaining, jobs, on_done)
        strikes.update(task.key for task in remaining)
        suspects += [task for task in remaining if strikes[task.key] > 1]  # start not announced
        remaining = [task for task in remaining if strikes[task.key] <= 1]
        for task in suspects:
            started = time.monotonic()
            again, _ = _pass([task], 1, on_done)
            if again:
                on_done(task, on_failure(task, _death(task, time.monotonic() - started)))


def _pass(
    tasks: list[UnitTask], jobs: int, on_done: OnDone
) -> tuple[list[UnitTask], list[UnitTask]]:
    """One pool over ``tasks``; if it breaks: (tasks that had started, tasks that had not)."""
    backend = tasks[0].backend
    context = _context(backend)
    started = context.Queue()
    unfinished = {task.key: task for task in tasks}
    with ProcessPoolExecutor(
        max_workers=min(jobs, len(tasks)),
        mp_context=context,
        initializer=_start_worker,
        initargs=(backend, started),
    ) as pool:
        futures = {pool.submit(_announced, task): task for task in tasks}
        broken = False
        for future in as_completed(futures):
            task = futures[future]
            try:
                outcome = future.result()
            except BrokenProcessPool:
                broken = True
                continue
            del unfinished[task.key]
            on_done(task, outcome)
    if not broken:
        return [], []
    announced = set()
    while True:
        try:
            announced.add(started.get(timeout=0.1))
        except queue.Empty:
            break
    suspects = [t for t in unfinished.values() if t.key in announced]
    return suspects, [t for t in unfinished.values() if t.key not in announced]


def _context(backend: str) -> multiprocessing.context.BaseContext:
    """The fork server's context, the server started for ``backend`` if it is not running;
    a spawning context for any other backend (OpenGL is loaded once, for one platform)."""
    global _FORK_SERVER_BACKEND
    if _FORK_SERVER_BACKEND not in (None, backend):
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    if _FORK_SERVER_BACKEND is None:
        context.set_forkserver_preload(PRELOADED)
        saved = os.environ.get("PYOPENGL_PLATFORM")
        os.environ["PYOPENGL_PLATFORM"] = backend  # the server's environment, as it starts
        try:
            multiprocessing.forkserver.ensure_running()
        finally:
            if saved is None:
                del os.environ["PYOPENGL_PLATFORM"]
            else:
                os.environ["PYOPENGL_PLATFORM"] = saved
        _FORK_SERVER_BACKEND = backend
    return context


def _death(task: UnitTask, seconds: float) -> str:
    if task.timeout and seconds >= task.timeout:
        return (
            f"{task.scene}: timed out after {task.timeout:g} s (--timeout); the worker was "
            f"stuck in native code and ended {NATIVE_GRACE:g} s later"
        )
    frames = ", ".join(task.frames)
    return f"{task.scene}: the worker process died while rendering frames {frames}"


def _start_worker(backend: str, started: Any) -> None:
    global _STARTED
    _STARTED = started
    select_backend(backend)  # before anything imports OpenGL
    keep_freed_memory()


def _announced(task: UnitTask) -> UnitOutcome:
    _STARTED.put(task.key)
    return run_unit(task)


__all__ = ["failed_unit", "run_in_workers"]

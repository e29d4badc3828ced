"""Tasks run by worker processes (``-j N``), surviving a worker that dies.

In: the tasks (:class:`~harness.run.workers.UnitTask`) and a worker count; out: each
task's :class:`~harness.run.workers.UnitOutcome`, handed to ``on_done`` in completion
order (callers put them back in declared order).  A task that kills its worker again
when retried alone gets ``on_failure``'s outcome, and the rest of the run goes on.
Workers are forked from multiprocessing's fork server, which imports no OpenGL; each
worker renders through a render process of its own, as ``-j 1`` does.
"""

from __future__ import annotations

import multiprocessing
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
#: What a worker imports, imported once by the fork server (it renders in a child).
PRELOADED = ["harness.run.workers"]


def run_in_workers(
    tasks: Sequence[UnitTask], jobs: int, on_done: OnDone, on_failure: OnFailure
) -> None:
    """Run ``tasks`` in ``jobs`` workers; a task whose worker dies gets ``on_failure``."""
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
    context = _context()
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


def _context() -> multiprocessing.context.BaseContext:
    """The fork server's context, the server preloading :data:`PRELOADED`."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(PRELOADED)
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

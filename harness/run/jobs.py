"""What ``-j N`` means: how many processes run the work (a module of its own, so
that the CLI can ask before it imports the machinery that runs them).

``-j 0`` is one worker per core, but never more workers than the work pays for:
each worker starts by importing the renderer and making a context, which costs
about as much as :data:`RENDERS_PER_WORKER` renders of 256² do, so a suite of
fewer renders than that runs in one process, as ``-j 1`` runs it.
"""

from __future__ import annotations

import os

#: 256²-equivalent renders that take about as long as a worker's start.
RENDERS_PER_WORKER = 1000


def worker_count(jobs: int, renders: float | None = None) -> int:
    """``jobs`` workers; for ``-j 0``, one per core, or fewer for ``renders`` (256² renders,
    each size counted by its pixels) that pay for fewer."""
    if jobs > 0:
        return jobs
    cores = os.cpu_count() or 1
    if renders is None:
        return cores
    return max(1, min(cores, int(renders // RENDERS_PER_WORKER)))

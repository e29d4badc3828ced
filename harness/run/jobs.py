"""What ``-j N`` means: how many processes run the work (a module of its own, so
that the CLI can ask before it imports the machinery that runs them)."""

from __future__ import annotations

import os


def worker_count(jobs: int) -> int:
    """``-j 0`` means one worker per core."""
    return jobs if jobs > 0 else os.cpu_count() or 1

"""harness.run.jobs: how many workers ``-j`` means."""

from __future__ import annotations

import os

from harness.run.jobs import worker_count


def test_zero_means_one_worker_per_core() -> None:
    assert worker_count(0) == (os.cpu_count() or 1)


def test_a_number_is_that_many_workers() -> None:
    assert [worker_count(n) for n in (1, 2, 7)] == [1, 2, 7]

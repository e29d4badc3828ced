"""harness.run.jobs: how many workers ``-j N`` runs, ``-j 0`` never more than the work pays for."""

from __future__ import annotations

import pytest

from harness.run.jobs import RENDERS_PER_WORKER, worker_count


def test_a_number_of_jobs_is_that_many_workers() -> None:
    assert worker_count(1) == 1
    assert worker_count(3, renders=10) == 3


def test_zero_is_a_worker_per_core_that_the_work_pays_for(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("os.cpu_count", lambda: 4)
    assert worker_count(0) == 4
    assert worker_count(0, renders=455) == 1  # the default suite: one process, as -j 1
    assert worker_count(0, renders=2 * RENDERS_PER_WORKER) == 2
    assert worker_count(0, renders=100 * RENDERS_PER_WORKER) == 4
    monkeypatch.setattr("os.cpu_count", lambda: None)
    assert worker_count(0, renders=100 * RENDERS_PER_WORKER) == 1

"""harness.parallel: how many workers ``-j`` means (running them: tests/test_dispatch.py)."""

from __future__ import annotations

import os

import pytest

from harness.parallel import worker_count


def test_zero_means_one_worker_per_core() -> None:
    assert worker_count(0) == (os.cpu_count() or 1)


def test_a_number_is_that_many_workers() -> None:
    assert [worker_count(n) for n in (1, 2, 7)] == [1, 2, 7]


def test_a_worker_starts_on_its_backend_with_a_heap_that_keeps_freed_memory(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import harness.parallel as parallel

    calls: list[str] = []
    monkeypatch.setattr(parallel, "select_backend", lambda backend: calls.append(backend))

    def keep() -> bool:
        calls.append("heap")
        return True

    monkeypatch.setattr(parallel, "keep_freed_memory", keep)
    monkeypatch.setattr(parallel, "_STARTED", None, raising=False)
    parallel._start_worker("egl", "queue")
    assert calls == ["egl", "heap"]
    assert parallel._STARTED == "queue"

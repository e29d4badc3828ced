"""run.parallel: how a worker starts (running tasks in workers: tests/run/test_dispatch.py)."""

from __future__ import annotations

import pytest


def test_a_worker_starts_on_its_backend_with_a_heap_that_keeps_freed_memory(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import harness.run.parallel as parallel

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

"""harness.timeout: a time limit raised in the main thread, ignored elsewhere."""

from __future__ import annotations

import threading
import time

import pytest

from harness.timeout import WorkTimedOut, deadline


def test_work_past_the_deadline_is_stopped_naming_it() -> None:
    message = r"^scene x: timed out after 0.2 s \(--timeout\)$"
    with pytest.raises(WorkTimedOut, match=message), deadline(0.2, "scene x"):
        time.sleep(30)


def test_an_except_exception_in_the_work_cannot_swallow_it() -> None:
    def stubborn() -> None:
        try:
            while True:
                pass
        except Exception:
            pass

    with pytest.raises(WorkTimedOut), deadline(0.1, "x"):
        stubborn()


def test_work_that_finishes_in_time_is_untouched_and_the_timer_is_disarmed() -> None:
    with deadline(0.2, "x"):
        value = 1 + 1
    time.sleep(0.3)  # would raise here if the timer were still armed
    assert value == 2


def test_outside_the_main_thread_there_is_no_limit() -> None:
    finished: list[bool] = []

    def work() -> None:
        with deadline(0.05, "x"):
            time.sleep(0.2)
        finished.append(True)

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert finished == [True]

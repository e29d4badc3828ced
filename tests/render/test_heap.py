"""The heap keeps what a frame frees: measured by the page faults of the next frames."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from harness.render import heap

ROOT = Path(__file__).resolve().parents[2]
GLIBC = heap._glibc()
MALLOC_SETTINGS = ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "GLIBC_TUNABLES")
UNTUNED = {name: value for name, value in os.environ.items() if name not in MALLOC_SETTINGS}

# Eight 4 MB arrays a frame, all dropped together (as check drops a frame's images).
FRAMES = """
import resource, sys
import numpy as np
from harness.render.heap import keep_freed_memory
if sys.argv[1] == "keep":
    assert keep_freed_memory()
def frame():
    return [np.ones((1024, 1024), np.float32) for _ in range(8)]
frame(); frame()
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(20):
    frame()
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


def page_faults(mode: str) -> int:
    """Minor page faults of 20 such frames in a fresh process, after two to warm up."""
    done = subprocess.run(
        [sys.executable, "-c", FRAMES, mode],
        capture_output=True,
        text=True,
        env={**UNTUNED, "PYTHONPATH": str(ROOT)},
        check=True,
    )
    return int(done.stdout)


@pytest.mark.skipif(not GLIBC, reason="malloc's thresholds are glibc's")
def test_freed_frames_are_reused_instead_of_faulted_in_again() -> None:
    pages_per_frame = 8 * 1024 * 1024 * 4 // os.sysconf("SC_PAGE_SIZE")
    adaptive, kept = page_faults("adaptive"), page_faults("keep")
    assert adaptive > 5 * pages_per_frame  # glibc gives frame after frame back (of 20)
    assert kept < pages_per_frame // 10  # kept: the frames reuse it


def test_without_glibc_nothing_changes(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_confstr(name: str) -> str:
        raise ValueError(f"unrecognized configuration name {name!r}")

    monkeypatch.setattr(os, "confstr", no_confstr)
    assert heap.keep_freed_memory() is False


@pytest.mark.skipif(not GLIBC, reason="malloc's thresholds are glibc's")
@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("MALLOC_TRIM_THRESHOLD_", "1000000"),
        ("MALLOC_MMAP_THRESHOLD_", "65536"),
        ("GLIBC_TUNABLES", "glibc.malloc.trim_threshold=1000000"),
    ],
)
def test_a_threshold_set_in_the_environment_is_left_as_it_is(
    monkeypatch: pytest.MonkeyPatch, name: str, value: str
) -> None:
    monkeypatch.setenv(name, value)
    assert heap.keep_freed_memory() is False

"""Whole ``harness check -j 1`` and ``-j 2`` processes against a bare pyrender loop.

    .venv/bin/python benchmarks/bench_jobs.py [--renders N] [--rounds R]

Generates a scene of N / 4 Pose frames at 256² (four representations each) with
:func:`bench_check.generated_workload`, which also makes its goldens, then times
in interleaved rounds (the order reversed every other round): the bare loop
(``bare_render.py --direct-readback``, the same renders by a script that never
imports the harness), ``check -j 2``, ``check -j 2`` with llvmpipe rasterising
on one thread in each worker (``LP_NUM_THREADS=1``), and ``check -j 1``.
Prints each one's median wall time and its speed against the bare loop's.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_check  # the benchmarks folder, put on the path above


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--renders", type=int, default=4000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-jobs-"))
    # Turns of 10° to 350°: at a thousand frames, those within a degree of 0° or 360°
    # hardly move for a pivot shift, and the audit refuses them.
    bench_check.SCENE_SCRIPT = bench_check.SCENE_SCRIPT.replace(
        "angle=360 * i / {frames}", "angle=10 + 340 * i / {frames}"
    )
    load = bench_check.generated_workload("jobs", 256, args.renders, work)
    check = [sys.executable, "-P", "-m", "harness", "check", "--scenes", str(load.scenes),
             "--golden", str(load.golden), "--out", str(work / "out")]  # fmt: skip
    environment = {**os.environ, "PYTHONPATH": str(bench_check.ROOT)}
    runs = {
        "bare loop": (load.bare_argv("--direct-readback"), environment),
        "check -j 2": ([*check, "-j", "2"], environment),
        "check -j 2, one raster thread a worker": (
            [*check, "-j", "2"],
            {**environment, "LP_NUM_THREADS": "1"},
        ),
        "check -j 1": ([*check, "-j", "1"], environment),
    }
    times: dict[str, list[float]] = {name: [] for name in runs}
    for round_ in range(args.rounds):
        for name in list(runs) if round_ % 2 == 0 else list(runs)[::-1]:
            argv, env = runs[name]
            start = time.perf_counter()
            subprocess.run(argv, check=True, capture_output=True, env=env)
            times[name].append(time.perf_counter() - start)
    bare = statistics.median(times["bare loop"])
    print(f"{load.renders} renders at 256², medians of {args.rounds} interleaved rounds")
    for name, values in times.items():
        median = statistics.median(values)
        print(f"{name:>40}: {median:6.2f} s ({min(values):.2f}–{max(values):.2f})"
              f"  speed {bare / median:.2f}× the bare loop's")  # fmt: skip


if __name__ == "__main__":
    main()

"""Whole ``harness check`` processes of two source trees, interleaved: is a change worth it?

    .venv/bin/python benchmarks/ab_check.py OLD_TREE [--rounds N] [--failing] [-- CHECK_ARGS]

OLD_TREE is another checkout (``git worktree add /tmp/old HEAD~1``); this
tree is the new one.  Each round runs ``python -P -m harness check`` of the
default suite from each tree in turn (the order reversed every other round),
with ``PYTHONPATH`` naming the tree, and times the whole process, its render
processes and workers included.  ``--failing`` checks against goldens with a
6×6 block of every frame inverted (as ``bench_report.py`` makes them), so every
frame fails and writes its evidence.  Prints the medians and the new/old ratios
of wall and CPU time.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--failing", action="store_true")
    parser.add_argument("check_args", nargs="*")
    args = parser.parse_args()
    trees = {"old": args.old.resolve(), "new": ROOT}
    work = Path(tempfile.mkdtemp(prefix="ab-check-"))
    golden = ROOT / "golden"
    if args.failing:
        sys.path.insert(0, str(ROOT / "benchmarks"))
        import bench_report

        golden = work / "golden"
        bench_report.perturbed_goldens(golden)
    wall: dict[str, list[float]] = {name: [] for name in trees}
    cpu: dict[str, list[float]] = {name: [] for name in trees}
    for index in range(args.rounds):
        order = list(trees) if index % 2 == 0 else list(trees)[::-1]
        for name in order:
            tree = trees[name]
            command = [
                sys.executable, "-P", "-m", "harness", "check", "--scenes", str(tree / "scenes"),
                "--golden", str(golden), "--out", str(work / name), *args.check_args,
            ]  # fmt: skip
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            started = time.perf_counter()
            subprocess.run(
                command, capture_output=True, cwd=tree, env={**os.environ, "PYTHONPATH": str(tree)}
            )
            wall[name].append(time.perf_counter() - started)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu[name].append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    for name in trees:
        print(
            f"{name}: wall median {statistics.median(wall[name]):.3f} s "
            f"(min {min(wall[name]):.3f}), cpu median {statistics.median(cpu[name]):.3f} s"
        )
    ratio = statistics.median(wall["new"]) / statistics.median(wall["old"])
    cpu_ratio = statistics.median(cpu["new"]) / statistics.median(cpu["old"])
    print(f"new/old: wall {ratio:.3f}, cpu {cpu_ratio:.3f} ({args.rounds} interleaved rounds)")


if __name__ == "__main__":
    main()

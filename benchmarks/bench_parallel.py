"""``harness check -j 2`` against ``-j 1`` and against today's one-process runner.

    .venv/bin/python benchmarks/bench_parallel.py [--scenes S] [--frames F] [--repeat R]

Generates a suite of S scenes of F frames (four representations each: S×F×4
renders, 256×256), makes its goldens, then runs, alternating and R times
each, every configuration in a fresh process (imports and renderer start
included, as a user pays them):

* ``today``: :func:`harness.run.runner.run_check` in one process (the runner
  every ``-j`` builds on);
* ``-j 1``: :func:`harness.run.dispatch.run_suite` in one process;
* ``-j 2``: the same with two spawned workers.

Prints the best wall time of each, the ratios ``-j 1 / -j 2`` (goal ≥ 1.7 on
a 2-core machine) and ``-j 1 / today`` (goal ≤ 1, within noise), each
worker's peak resident memory (``ru_maxrss``, reported by the workers), and
the time to the first frame judged.  CPU seconds (the process and its
workers) are printed beside the wall time: on a machine shared with other
work, they show whether ``-j 1`` costs more than today even when the wall
clock is noisy.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

SCENE = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="gen{index:02d}",
    frames=[
        Pose(name=f"f{{i:03d}}", rotation=AxisAngle(axis=(1, {index} + 1, 0.5), angle=20 + 3 * i),
             pivot=(0.2, -0.1, 0.05 * {index}))
        for i in range({frames})
    ],
)
"""


def child(args: argparse.Namespace) -> None:
    """One measured run, in this (fresh) process; prints a JSON line."""
    start = time.perf_counter()
    first: list[float] = []
    workers: dict[int, int] = {}
    from harness.run.evidence import EvidenceFolder
    from harness.scene.loader import load_suite

    suite = load_suite(args.scenes)
    evidence = EvidenceFolder(args.out, golden_root=args.golden)
    evidence.reset()
    if args.mode == "today":
        from harness.render.renderer import shared_renderer
        from harness.run.runner import run_check
        from harness.store.golden import GoldenStore

        run = run_check(suite, [], GoldenStore(args.golden), shared_renderer("osmesa"), evidence)
    else:
        from harness.run.dispatch import RunOptions, run_suite
        from harness.run.workers import UnitOutcome, UnitTask

        def on_unit(task: UnitTask, outcome: UnitOutcome) -> None:
            first.append(time.perf_counter() - start)
            workers[outcome.worker] = max(workers.get(outcome.worker, 0), outcome.peak_rss_kib)

        options = RunOptions(
            command="check", golden=args.golden, out=args.out, backend="osmesa", jobs=args.jobs
        )
        run = run_suite(suite, [], options, on_unit=on_unit)
    assert run.exit_code == 0, "the generated suite must pass against its own goldens"
    frames = sum(len(s.frames) for s in run.scenes)
    print(
        json.dumps(
            {
                "wall": time.perf_counter() - start,
                "first_frame": first[0] if first else None,
                "workers": workers,
                "frames": frames,
            }
        )
    )


@dataclass(frozen=True, kw_only=True)
class Run:
    wall: float  # the whole process, interpreter start and imports included
    cpu: float  # user + system seconds of the process and its workers
    first_frame: float | None  # seconds from the start of the run to the first unit judged
    workers: dict[str, int]  # pid -> peak resident KiB


def measure(mode: str, jobs: int, root: Path) -> Run:
    command = [
        sys.executable, __file__, "--child", mode, "--jobs", str(jobs),
        "--scenes-dir", str(root / "scenes"), "--golden", str(root / "golden"),
        "--out", str(root / f"out-{mode}-{jobs}"),
    ]  # fmt: skip
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    reported = json.loads(done.stdout.strip().splitlines()[-1])
    return Run(wall=wall, cpu=cpu, first_frame=reported["first_frame"], workers=reported["workers"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--child", choices=["today", "dispatch"], dest="mode")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--scenes-dir", type=Path, dest="scenes_dir")
    parser.add_argument("--golden", type=Path)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    if args.mode:
        args.scenes = args.scenes_dir
        child(args)
        return
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "scenes").mkdir()
        for index in range(args.scenes):
            text = SCENE.format(index=index, frames=args.frames)
            (root / "scenes" / f"gen{index:02d}.py").write_text(text)
        subprocess.run(
            [sys.executable, "-m", "harness", "update", "-j", "2",
             "--scenes", str(root / "scenes"), "--golden", str(root / "golden")],
            check=True, capture_output=True,
        )  # fmt: skip
        renders = args.scenes * args.frames * 4
        print(
            f"suite: {args.scenes} scenes x {args.frames} frames x 4 representations = "
            f"{renders} renders at 256x256; best of {args.repeat}, each in a fresh process"
        )
        configs = {"today": ("today", 1), "-j 1": ("dispatch", 1), "-j 2": ("dispatch", 2)}
        runs: dict[str, list[Run]] = {name: [] for name in configs}
        for _ in range(args.repeat):
            for name, (mode, jobs) in configs.items():
                runs[name].append(measure(mode, jobs, root))
        best = {name: min(results, key=lambda r: r.wall) for name, results in runs.items()}
        for name, run in best.items():
            first = "" if run.first_frame is None else f"; first frame {run.first_frame:.2f} s"
            print(f"{name:>6}: {run.wall:6.2f} s wall, {run.cpu:6.2f} s cpu{first}")
        print(f"ratio -j 1 / -j 2: {best['-j 1'].wall / best['-j 2'].wall:.2f}  (goal >= 1.7)")
        print(
            f"ratio -j 1 / today: {best['-j 1'].wall / best['today'].wall:.2f} wall, "
            f"{best['-j 1'].cpu / best['today'].cpu:.2f} cpu  (goal <= 1, within noise)"
        )
        for pid, kib in sorted(best["-j 2"].workers.items()):
            print(f"worker {pid}: peak resident memory {kib / 1024:.0f} MiB")


if __name__ == "__main__":
    main()

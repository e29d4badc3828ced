"""What ``harness check`` costs on top of rendering, and whether memory grows with frames.

    .venv/bin/python benchmarks/bench_check.py [--repeat R]

1. Runs ``check`` on the default suite (``scenes/`` against ``golden/``) and a
   bare pyrender loop that builds the same poses and renders the same number
   of images at the same size on the same stage, alternating, best of R;
   prints the ratio, so that it measures what comparison, hashing and I/O
   add.  Goal: ratio ≤ 1.25.  The ratio to the renders alone is printed too.
2. Runs ``check`` on generated scenes of growing length and prints the peak
   memory traced during each.  Goal: it does not grow with the frame count.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from harness.evidence import EvidenceFolder
from harness.frames import Pose
from harness.golden import GoldenStore
from harness.loader import LoadedScene, Suite, load_suite
from harness.render import shared_renderer
from harness.rotations import AxisAngle
from harness.runner import run_check, run_update
from harness.scene import Scene
from harness.types import FloatArray

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Timing:
    wall: float
    cpu: float  # all of this process's threads, llvmpipe's included


def timed(work: Callable[[], object]) -> Timing:
    wall, cpu = time.perf_counter(), time.process_time()
    work()
    return Timing(time.perf_counter() - wall, time.process_time() - cpu)


def bare_loop(suite: Suite) -> tuple[Timing, Timing, int]:
    """The floor: build every pose of every frame (the same math ``check`` runs) and
    render each with nothing else.  Returns (pose time, render time, images)."""
    poses: list[tuple[tuple[int, int], FloatArray, tuple[float, float, float]]] = []

    def build() -> None:
        poses.extend(
            (loaded.scene.size, pose, frame.pivot)
            for loaded in suite.scenes
            for frame in loaded.scene.frames
            for pose in frame.transforms().values()
        )

    def render() -> None:
        gl = shared_renderer("osmesa")
        for size, pose, pivot in poses:
            target = gl._target(size)
            target.stage.place(pose, pivot)
            target.offscreen.render(target.stage.scene)

    return timed(build), timed(render), len(poses)


def full_check(suite: Suite, out: Path) -> Timing:
    evidence = EvidenceFolder(out, golden_root=ROOT / "golden")
    evidence.reset()
    outcome = []
    timing = timed(
        lambda: outcome.append(
            run_check(suite, [], GoldenStore(ROOT / "golden"), shared_renderer("osmesa"), evidence)
        )
    )
    assert outcome[0].exit_code == 0, "the suite must pass for the benchmark to mean anything"
    return timing


def generated(frames: int) -> Suite:
    scene = Scene(
        name="long_spin",
        frames=[
            Pose(
                name=f"f{i:04d}",
                rotation=AxisAngle(axis=(1, 2, 0.5), angle=360 * i / frames),
                pivot=(0.2, 0, 0),
            )
            for i in range(frames)
        ],
    )
    return Suite(scenes=(LoadedScene(script=Path("generated.py"), scene=scene),), failures=())


def peak_memory(frames: int, work: Path) -> tuple[float, float]:
    suite = generated(frames)
    store = GoldenStore(work / f"golden{frames}")
    assert run_update(suite, [], store, shared_renderer("osmesa")).exit_code == 0
    evidence = EvidenceFolder(work / f"out{frames}", golden_root=store.root)
    evidence.reset()
    tracemalloc.start()
    start = time.perf_counter()
    assert run_check(suite, [], store, shared_renderer("osmesa"), evidence).exit_code == 0
    elapsed = time.perf_counter() - start
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20, elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    suite = load_suite(ROOT / "scenes")
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch)
        bare_loop(suite)  # warm up: contexts, shaders, imports
        full_check(suite, work / "warm")
        posing, rendering, checked = [], [], []
        for i in range(args.repeat):
            pose_time, render_time, images = bare_loop(suite)
            posing.append(pose_time)
            rendering.append(render_time)
            checked.append(full_check(suite, work / f"out{i}"))
        frames = sum(len(s.scene.frames) for s in suite.scenes)
        print(
            f"default suite: {frames} frames, {images} images of 256x256 (OSMesa), "
            f"best of {args.repeat}"
        )
        best = {
            clock: [min(getattr(t, clock) for t in ts) for ts in (posing, rendering, checked)]
            for clock in ("wall", "cpu")
        }
        print(f"{'':22}{'wall s':>8}{'cpu s':>8}")
        for row, name in enumerate(("poses (4 paths)", "bare render loop", "harness check")):
            print(f"  {name:<20}{best['wall'][row]:8.2f}{best['cpu'][row]:8.2f}")
        print(f"  bare, per image     {best['wall'][1] / images * 1e3:8.2f} ms")
        for clock, (pose, render, check) in best.items():
            print(
                f"  {clock:<4} ratio check/(poses + bare renders) {check / (pose + render):6.3f}"
                f" (goal <= 1.25); check/bare renders alone {check / render:6.3f}"
            )
        print("peak traced memory of check against frame count:")
        for count in (25, 100, 400):
            peak, elapsed = peak_memory(count, work)
            print(f"  {count:4d} frames  peak {peak:6.1f} MiB  ({elapsed:5.1f} s)")


if __name__ == "__main__":
    main()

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
from pathlib import Path

from harness.evidence import EvidenceFolder
from harness.frames import Pose
from harness.golden import GoldenStore
from harness.loader import LoadedScene, Suite, load_suite
from harness.render import renderer
from harness.rotations import AxisAngle
from harness.runner import run_check, run_update
from harness.scene import Scene

ROOT = Path(__file__).resolve().parent.parent


def bare_loop(suite: Suite) -> tuple[float, float, int]:
    """The floor: build every pose of every frame (the same math ``check`` runs) and
    render each with nothing else.  Returns (pose seconds, render seconds, images)."""
    start = time.perf_counter()
    poses = [
        (loaded.scene.size, pose, frame.pivot)
        for loaded in suite.scenes
        for frame in loaded.scene.frames
        for pose in frame.poses().values()
    ]
    posed = time.perf_counter()
    for (width, height), pose, pivot in poses:
        gl = renderer(width, height, "osmesa")
        gl.stage.place(pose, pivot)
        gl._offscreen.render(gl.stage.scene)
    return posed - start, time.perf_counter() - posed, len(poses)


def full_check(suite: Suite, out: Path) -> float:
    evidence = EvidenceFolder(out, golden_root=ROOT / "golden")
    evidence.reset()
    start = time.perf_counter()
    result = run_check(suite, [], GoldenStore(ROOT / "golden"), "osmesa", evidence)
    elapsed = time.perf_counter() - start
    assert result.exit_code == 0, "the suite must pass for the benchmark to mean anything"
    return elapsed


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
    assert run_update(suite, [], store, "osmesa").exit_code == 0
    evidence = EvidenceFolder(work / f"out{frames}", golden_root=store.root)
    evidence.reset()
    tracemalloc.start()
    start = time.perf_counter()
    assert run_check(suite, [], store, "osmesa", evidence).exit_code == 0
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
        best_pose, best_render, best_check = min(posing), min(rendering), min(checked)
        bare = best_pose + best_render
        print(
            f"default suite: {frames} frames, {images} images of 256x256 (OSMesa), "
            f"best of {args.repeat}"
        )
        print(f"  poses (4 paths)     {best_pose:7.2f} s")
        per_image = best_render / images * 1e3
        print(f"  bare render loop    {best_render:7.2f} s  {per_image:6.2f} ms/image")
        print(
            f"  harness check       {best_check:7.2f} s  {best_check / images * 1e3:6.2f} ms/image"
        )
        print(f"  ratio check/(poses + bare renders)  {best_check / bare:6.3f}   (goal <= 1.25)")
        print(f"  ratio check/bare renders alone      {best_check / best_render:6.3f}")
        print("peak traced memory of check against frame count:")
        for count in (25, 100, 400):
            peak, elapsed = peak_memory(count, work)
            print(f"  {count:4d} frames  peak {peak:6.1f} MiB  ({elapsed:5.1f} s)")


if __name__ == "__main__":
    main()

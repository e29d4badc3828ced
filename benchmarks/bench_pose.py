"""How well the pose is read back from the pixels (:mod:`harness.judge.pose`), and its cost.

    .venv/bin/python benchmarks/bench_pose.py [--per-frame K] [--held-out N] [--seed S]
                                              [--backend osmesa|egl]

Every committed frame (its golden's colour and depth, as ``check`` loads
them) is perturbed K times, and N held-out poses (a random rotation and a
random centre within ±0.3, rendered at 256²) once each: the cube turned by a
random angle, log-uniform in 0.05°–20°, about a random axis through the
frame's pivot moved by a random shift, log-uniform in 0.002–0.2 in length.
The perturbed frame is rendered, both images' poses are read back, and their
difference (:func:`~harness.judge.pose.pose_difference`) is compared with the
perturbation, worked out by scipy (never by the project's quaternion module):

* the angle error, |recovered angle − applied angle|: median, and the 99th
  percentile of the error less the issue's allowance (0.001° + 0.1% of the
  turn; at most 0 meets it);
* the axis error for turns of 0.1° or more (degrees between the axes);
* the centre error of each perturbed frame read alone, against its true
  centre: with three faces the read centre, with two the midpoint of the
  edge segment their pixels allow (how long that segment's half is, and how
  far the true centre lies from it);
* milliseconds per :func:`~harness.judge.pose.read_pose` from images in memory.

Pairs where either image shows one face only (no rotation) are counted, not
measured.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from harness.geometry.types import FloatArray
from harness.judge.pose import ReadPose, pose_difference, read_pose
from harness.render.image import RenderedImage
from harness.render.renderer import PyrenderRenderer, shared_renderer
from harness.scene.loader import load_suite
from harness.store.golden import GoldenStore

ROOT = Path(__file__).resolve().parent.parent
SIZE = (256, 256)
TURNS_DEG = (0.05, 20.0)
SHIFTS = (0.002, 0.2)


@dataclass
class Tally:
    """Every figure measured, kept whole for the percentiles."""

    angle_error: list[float] = field(default_factory=list)
    allowance_excess: list[float] = field(default_factory=list)  # error − (0.001° + 0.1%·turn)
    axis_error: list[float] = field(default_factory=list)  # turns ≥ 0.1°
    centre_three: list[float] = field(default_factory=list)
    centre_two: list[float] = field(default_factory=list)  # the segment's midpoint
    half_two: list[float] = field(default_factory=list)  # the segment's half-length
    off_two: list[float] = field(default_factory=list)  # the true centre's distance from it
    two_unbracketed: int = 0  # two faces, an end hidden: no segment
    read_ms: list[float] = field(default_factory=list)
    pairs: int = 0
    undetermined: int = 0  # a pair with one face only in either image


def timed_read(image: RenderedImage, tally: Tally) -> ReadPose:
    start = time.perf_counter()
    read = read_pose(image.color, image.depth)
    tally.read_ms.append(1000 * (time.perf_counter() - start))
    return read


def perturbation(
    rng: np.random.Generator, transform: FloatArray, pivot: NDArray[np.float64]
) -> tuple[FloatArray, Rotation, float, NDArray[np.float64]]:
    """A random turn about the pivot moved by a random shift: the perturbed transform, the
    turn (world), its angle in degrees, and the centre it puts the cube at."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = math.exp(rng.uniform(*np.log(TURNS_DEG)))
    shift = rng.normal(size=3)
    shift *= math.exp(rng.uniform(*np.log(SHIFTS))) / np.linalg.norm(shift)
    turn = Rotation.from_rotvec(axis * math.radians(angle))
    about = pivot + shift  # x ↦ E(x − a) + a, after the frame's own transform
    moved = np.eye(4)
    moved[:3, :3] = turn.as_matrix()
    moved[:3, 3] = about - turn.apply(about)
    perturbed = moved @ transform
    return perturbed, turn, angle, perturbed[:3, 3].copy()


def measure(
    tally: Tally,
    base: RenderedImage,
    perturbed: RenderedImage,
    turn: Rotation,
    angle: float,
    centre: NDArray[np.float64],
) -> None:
    golden, actual = timed_read(base, tally), timed_read(perturbed, tally)
    tally.pairs += 1
    faces = len(actual.faces)
    if faces == 3 and actual.centre is not None:
        tally.centre_three.append(float(np.linalg.norm(actual.centre - centre)))
    elif faces == 2 and actual.edge_segment is not None:
        start, end = actual.edge_segment
        tally.centre_two.append(float(np.linalg.norm((start + end) / 2 - centre)))
        tally.half_two.append(float(np.linalg.norm(end - start)) / 2)
        tally.off_two.append(segment_distance(centre, start, end))
    elif faces == 2:
        tally.two_unbracketed += 1
    difference = pose_difference(actual, golden)
    if difference.angle_deg is None:
        tally.undetermined += 1
        return
    error = abs(difference.angle_deg - angle)
    tally.angle_error.append(error)
    tally.allowance_excess.append(error - (1e-3 + 1e-3 * angle))
    if angle >= 0.1 and difference.axis is not None:
        applied = turn.as_rotvec() / np.linalg.norm(turn.as_rotvec())
        cosine = float(np.clip(np.dot(difference.axis, applied), -1.0, 1.0))
        tally.axis_error.append(math.degrees(math.acos(cosine)))


def segment_distance(
    point: NDArray[np.float64], start: NDArray[np.float64], end: NDArray[np.float64]
) -> float:
    span = end - start
    along = float(np.clip((point - start) @ span / max(float(span @ span), 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(point - (start + along * span)))


def committed(tally: Tally, renderer: PyrenderRenderer, rng: np.random.Generator, k: int) -> int:
    suite, store = load_suite(ROOT / "scenes"), GoldenStore(ROOT / "golden")
    frames = 0
    for loaded in suite.scenes:
        scene = loaded.scene
        for frame in scene.frames:
            frames += 1
            transform = frame.transforms()[frame.representations[0]]
            golden = store.load(scene.name, frame.name, scene.size)
            for _ in range(k):
                perturbed, turn, angle, centre = perturbation(
                    rng, transform, np.asarray(frame.pivot, dtype=float)
                )
                image = renderer.render(perturbed, frame.pivot, scene.size)
                measure(tally, golden, image, turn, angle, centre)
    return frames


def held_out(tally: Tally, renderer: PyrenderRenderer, rng: np.random.Generator, n: int) -> None:
    for _ in range(n):
        transform = np.eye(4)
        transform[:3, :3] = Rotation.random(random_state=rng).as_matrix()
        transform[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        pivot = transform[:3, 3] + rng.uniform(-0.4, 0.4, 3)
        marker = (float(pivot[0]), float(pivot[1]), float(pivot[2]))
        base = renderer.render(transform, marker, SIZE)
        perturbed, turn, angle, centre = perturbation(rng, transform, pivot)
        measure(tally, base, renderer.render(perturbed, marker, SIZE), turn, angle, centre)


def row(name: str, values: list[float], unit: str, digits: str = ".2e") -> str:
    if not values:
        return f"| {name} | 0 | | | |"
    v = np.asarray(values)
    return (
        f"| {name} | {len(v)} | {np.median(v):{digits}}{unit} | "
        f"{np.percentile(v, 99):{digits}}{unit} | {v.max():{digits}}{unit} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--per-frame", type=int, default=3, help="perturbations of each frame")
    parser.add_argument("--held-out", type=int, default=200, help="random poses, once each")
    parser.add_argument("--seed", type=int, default=25)
    parser.add_argument("--backend", default="osmesa", choices=("osmesa", "egl"))
    args = parser.parse_args()
    renderer = shared_renderer(args.backend)
    rng = np.random.default_rng(args.seed)
    tally = Tally()
    start = time.perf_counter()
    frames = committed(tally, renderer, rng, args.per_frame)
    held_out(tally, renderer, rng, args.held_out)
    wall = time.perf_counter() - start
    excess = np.asarray(tally.allowance_excess)
    print(
        f"{args.backend}: {frames} committed frames × {args.per_frame} perturbations and "
        f"{args.held_out} held-out poses: {tally.pairs} pairs, {tally.undetermined} with one "
        f"face only in either image (not measured); turns {TURNS_DEG[0]}°–{TURNS_DEG[1]}°, "
        f"pivot shifts {SHIFTS[0]}–{SHIFTS[1]}; {wall:.0f} s in all"
    )
    print("| figure | n | median | 99th percentile | worst |")
    print("| --- | ---: | ---: | ---: | ---: |")
    print(row("angle error, °", tally.angle_error, ""))
    print(row("angle error − (0.001° + 0.1% of the turn), °", tally.allowance_excess, ""))
    print(row("axis error (turns ≥ 0.1°), °", tally.axis_error, "", ".3f"))
    print(row("centre error, three faces", tally.centre_three, ""))
    print(row("centre error, two faces (segment midpoint)", tally.centre_two, ""))
    print(row("two faces: the segment's half-length", tally.half_two, ""))
    print(row("two faces: the true centre's distance from the segment", tally.off_two, ""))
    print(row("read_pose, ms a frame (256², in memory)", tally.read_ms, "", ".2f"))
    print(
        f"99th-percentile angle error within 0.001° + 0.1% of the turn: "
        f"{'yes' if np.percentile(excess, 99) <= 0 else 'no'}; "
        f"two faces with an end hidden (no segment): {tally.two_unbracketed}"
    )


if __name__ == "__main__":
    main()

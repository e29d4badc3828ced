"""What a check on each backend catches, judged against the committed OSMesa goldens.

    .venv/bin/python benchmarks/bench_backends.py

For each backend (``osmesa``: the strict rule; ``egl``: the cross-rasterizer
rule of :mod:`harness.judge.cross_backend`, since the goldens record osmesa), in a
process of its own (PyOpenGL's platform is fixed at first import), every
frame of the default suite is rendered and judged exactly as ``check``
judges it (:func:`harness.run.runner.judge_frame`):

* at its own pose (it must pass), and with cross-CPU noise added: ±2 levels
  of shading and ±1e-6 of depth on a random half of the pixels;
* turned 0.5° about x, y, z and an oblique axis through the pivot (each must fail);
* with the pivot moved 0.005 along x, y and z, where the move can be seen at
  all (:func:`harness.judge.audit.perturbations`): the fraction caught;
* turned by growing angles (0.005° to 0.5°) about each of the four axes: the
  smallest angle caught, per frame and axis; the table gives the largest of
  those (the smallest angle caught in *every* frame), and it is checked
  again with noise.

Prints a Markdown table, one column per backend.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
AXES = {
    "x": (1.0, 0.0, 0.0),
    "y": (0.0, 1.0, 0.0),
    "z": (0.0, 0.0, 1.0),
    "oblique": (0.3, -0.8, 0.5),
}
ANGLES = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)


def add_noise(image: Any, rng: np.random.Generator) -> Any:
    """Shading off by up to ±2 levels and depth by ±1e-6 on a random half of the pixels."""
    from harness.render.image import RenderedImage

    hit = rng.random(image.depth.shape) < 0.5
    shade = rng.integers(-2, 3, image.color.shape) * hit[..., None]
    color = np.clip(image.color.astype(np.int16) + shade, 0, 255).astype(np.uint8)
    covered = image.depth > 0
    depth = image.depth + (rng.uniform(-1e-6, 1e-6, image.depth.shape) * hit * covered)
    return RenderedImage(color=color, depth=depth.astype(np.float32))


def worker(backend: str) -> dict[str, Any]:
    """Everything measured on ``backend``, as one JSON-ready record."""
    from harness.geometry import matrices
    from harness.judge.audit import perturbations
    from harness.render.renderer import PyrenderRenderer, RenderedFrame
    from harness.results.model import Status
    from harness.run.runner import judge_frame
    from harness.scene.loader import load_suite
    from harness.store.golden import GoldenStore
    from harness.store.variants import choose

    renderer = PyrenderRenderer(backend)
    store = GoldenStore(ROOT / "golden")
    rng = np.random.default_rng(0)
    tally: dict[str, list[int]] = {
        k: [0, 0] for k in ("same", "same_noisy", "turn_05", "pivot", "smallest_noisy")
    }
    smallest: list[float] = []
    rule = ""
    for loaded in load_suite(ROOT / "scenes").scenes:
        scene = loaded.scene
        judging = choose(store, scene.name, backend)
        rule = judging.rule.name if judging.rule else "strict"
        for frame in scene.frames:
            primary = frame.representations[0]
            pose = frame.transforms()[primary]

            def status(transform: Any, noisy: bool = False) -> Status:
                image = renderer.render(transform, frame.pivot, scene.size)  # noqa: B023
                if noisy:
                    image = add_noise(image, rng)
                rendered = RenderedFrame(frame=frame, images={primary: image})  # noqa: B023
                return judge_frame(
                    scene,  # noqa: B023
                    rendered,
                    judging.store,  # noqa: B023
                    judging.manifest,  # noqa: B023
                    None,
                    rule=judging.rule,  # noqa: B023
                ).status

            def turned(axis: tuple[float, float, float], degrees: float) -> Any:
                turn = matrices.matrix_from_axis_angle(axis, degrees, degrees=True)
                return matrices.rotation_about(turn, frame.pivot) @ pose  # noqa: B023

            count(tally["same"], status(pose) == Status.PASS)
            count(tally["same_noisy"], status(pose, noisy=True) == Status.PASS)
            for axis in AXES.values():
                count(tally["turn_05"], status(turned(axis, 0.5)) == Status.FAIL)
            for name, moved in perturbations(pose, frame.pivot).items():
                if name.startswith("pivot") and not isinstance(moved, str):
                    count(tally["pivot"], status(moved) == Status.FAIL)
            for axis in AXES.values():
                caught = next(
                    (a for a in ANGLES if status(turned(axis, a)) == Status.FAIL), float("inf")
                )
                smallest.append(caught)
                if caught != float("inf"):
                    noisy = status(turned(axis, caught), noisy=True) == Status.FAIL
                    count(tally["smallest_noisy"], noisy)
    return {"backend": backend, "rule": rule, "tally": tally, "smallest": smallest}


def count(cell: list[int], hit: bool) -> None:
    cell[0] += hit
    cell[1] += 1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--worker", metavar="BACKEND", help=argparse.SUPPRESS)
    parser.add_argument("--backends", nargs="+", default=["osmesa", "egl"])
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker)))
        return
    columns = []
    for backend in args.backends:  # one process each: the GL platform is fixed at import
        run = subprocess.run(
            [sys.executable, __file__, "--worker", backend],
            capture_output=True,
            text=True,
            check=True,
        )
        columns.append(json.loads(run.stdout.splitlines()[-1]))

    def ratio(column: dict[str, Any], key: str) -> str:
        hit, total = column["tally"][key]
        return f"{hit}/{total}" + (f" ({hit / total:.0%})" if key == "pivot" else "")

    def largest(column: dict[str, Any]) -> str:
        worst = max(column["smallest"])
        return "not all caught by 0.5°" if worst == float("inf") else f"{worst:g}°"

    print("| against the OSMesa goldens | " + " | ".join(
        f"{c['backend']} ({c['rule']} rule)" for c in columns) + " |")  # fmt: skip
    print("| --- |" + " ---: |" * len(columns))
    rows: list[tuple[str, Callable[[dict[str, Any]], str]]] = [
        ("same poses: pass", lambda c: ratio(c, "same")),
        ("same poses + cross-CPU noise: pass", lambda c: ratio(c, "same_noisy")),
        ("0.5° about x, y, z, oblique: fail", lambda c: ratio(c, "turn_05")),
        ("pivot moved 0.005 along x, y, z (visible moves): fail", lambda c: ratio(c, "pivot")),
        ("smallest turn caught in every frame, any of the 4 axes", largest),
        ("that turn + cross-CPU noise: fail", lambda c: ratio(c, "smallest_noisy")),
    ]
    for label, cell in rows:
        print(f"| {label} | " + " | ".join(cell(c) for c in columns) + " |")


if __name__ == "__main__":
    main()

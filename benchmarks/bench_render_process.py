"""What rendering in a process of its own costs a render, with and without work beside it.

    .venv/bin/python benchmarks/bench_render_process.py [--renders N] [--rounds R]

At each size (256², 512², 1024²), N renders of the turning cube, each of a
new pose, are timed three ways on OSMesa:

- **in process**: ``PyrenderRenderer.render_into`` the same two arrays, a
  render loop in one process (the baseline);
- **render process**: ``RenderProcess.render_each``, this process taking
  each image and doing nothing else with it, as a ``check`` that judged in
  no time would: what the traffic, the copy out of the ring and the two
  processes waking each other cost;
- **render process, each image copied again**: the same, with this process
  copying each image's colour and depth once more, as much memory traffic
  as judging a representation that agrees with the last (both images read).

Before timing, each way renders the N once, untimed: that warms each size's
context in both processes and touches the ring's slots, and the SHA-256 of
every image each way renders must be the same.  Then R rounds, the three
in turn, the order reversed every other round.  Printed: the median time a
render over the rounds, and its ratio to rendering in process.  The copy
in the third way is work done beside the renders, on whatever core
llvmpipe leaves: it shows what judging costs the renders before it does
anything but copy memory.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ["PYOPENGL_PLATFORM"] = "osmesa"  # before OpenGL is first imported

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from harness.geometry import matrices  # noqa: E402  (after the platform is chosen)
from harness.render.render_process import RenderProcess  # noqa: E402
from harness.render.renderer import PyrenderRenderer, RenderRequest  # noqa: E402

SIZES = ((256, 256), (512, 512), (1024, 1024))
PIVOT = (0.2, 0.0, 0.1)


def requests(count: int, size: tuple[int, int]) -> list[RenderRequest]:
    """The cube turned about ``PIVOT`` by ``count`` steps of a whole turn."""
    return [
        RenderRequest(
            matrices.rotation_about(
                matrices.matrix_from_axis_angle((1, 2, 0.5), 360 * k / count, degrees=True), PIVOT
            ),
            PIVOT,
            size,
        )
        for k in range(count)
    ]


Digest = Any  # hashlib's object, or None: no digest, as when timed


def in_process(renderer: PyrenderRenderer, work: list[RenderRequest], digest: Digest) -> None:
    width, height = work[0].size
    color = np.empty((height, width, 3), np.uint8)
    depth = np.empty((height, width), np.float32)
    for request in work:
        renderer.render_into(request.transform, request.pivot, request.size, color, depth)
        if digest is not None:  # rows top first, as a RenderedImage holds them
            digest.update(np.flip(color, axis=0).tobytes())
            digest.update(depth.tobytes())


def through(
    process: RenderProcess, work: list[RenderRequest], digest: Digest, *, copy_again: bool
) -> None:
    for image in process.render_each(work):
        if copy_again:
            np.copy(image.color)
            np.copy(image.depth)
        if digest is not None:
            digest.update(image.color.tobytes())
            digest.update(image.depth.tobytes())


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--renders", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=6)
    args = parser.parse_args()
    renderer = PyrenderRenderer("osmesa")
    process = RenderProcess("osmesa")
    ways: dict[str, Callable[[list[RenderRequest], Digest], None]] = {
        "in process": lambda work, digest: in_process(renderer, work, digest),
        "render process": lambda work, digest: through(process, work, digest, copy_again=False),
        "render process, each image copied again": (
            lambda work, digest: through(process, work, digest, copy_again=True)
        ),
    }
    print("| size | way | ms a render (median of rounds) | ratio to in process |")
    print("| --- | --- | ---: | ---: |")
    try:
        for size in SIZES:
            work = requests(args.renders, size)
            digests = {name: hashlib.sha256() for name in ways}
            for name, way in ways.items():  # untimed: warm, and every image the same bytes?
                way(work, digests[name])
            if len({digest.digest() for digest in digests.values()}) != 1:
                raise SystemExit(f"{size}: the ways' images differ")
            times: dict[str, list[float]] = {name: [] for name in ways}
            for round_ in range(args.rounds):
                order = list(ways) if round_ % 2 == 0 else list(reversed(ways))
                for name in order:
                    start = time.perf_counter()
                    ways[name](work, None)
                    times[name].append((time.perf_counter() - start) / args.renders * 1000)
            base = statistics.median(times["in process"])
            for name, values in times.items():
                ms = statistics.median(values)
                print(f"| {size[0]}×{size[1]} | {name} | {ms:.2f} | {ms / base:.3f} |")
    finally:
        process.close()


if __name__ == "__main__":
    main()

"""What reading a frame back costs: pyrender's own readback against ``harness.render.readback``.

    .venv/bin/python benchmarks/bench_readback.py [--frames F] [--repeat R]

For each size (256², 512², 1024²), F frames of the turning cube are drawn
once each on the harness's OSMesa renderer; each frame is then read back R
times by pyrender's own ``read_color_buf`` and ``read_depth_buf`` and R times
by the harness's, alternating, from the same GL state.  Both readbacks'
bytes are compared before timing.  Printed: the median time of one readback
(colour and depth) each way, their ratio, and the median time of a whole
render (drawing included) for scale.  The depth conversion alone, with no
GL call, is timed the same way (``pyrender`` restated verbatim in
``tests/render/test_readback.py``).
"""

from __future__ import annotations

import argparse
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
from harness.render.readback import linear_depth  # noqa: E402
from harness.render.renderer import PyrenderRenderer  # noqa: E402
from tests.render.test_readback import pyrender_linear_depth  # noqa: E402

SIZES = ((256, 256), (512, 512), (1024, 1024))


def timed(work: Callable[..., Any], *args: Any) -> float:
    start = time.perf_counter()
    work(*args)
    return time.perf_counter() - start


def measure(
    renderer: PyrenderRenderer, size: tuple[int, int], frames: int, repeat: int
) -> dict[str, float]:
    """Median milliseconds of a render, both readbacks and both depth conversions at ``size``."""
    import pyrender
    from OpenGL import GL

    renderer.open(size)
    gl = renderer._target(size).offscreen._renderer
    pivot = (0.2, 0.0, 0.1)

    def theirs() -> list[Any]:
        return [pyrender.Renderer.read_color_buf(gl), pyrender.Renderer.read_depth_buf(gl)]

    def ours() -> list[Any]:
        return [gl.read_color_buf(), gl.read_depth_buf()]

    times: dict[str, list[float]] = {
        name: [] for name in ("render", "theirs", "ours", "convert theirs", "convert ours")
    }
    for k in range(frames):
        rotation = matrices.matrix_from_axis_angle((1, 2, 0.5), 360 * k / frames, degrees=True)
        transform = matrices.rotation_about(rotation, pivot)
        times["render"].append(timed(renderer.render, transform, pivot, size))
        if [a.tobytes() for a in theirs()] != [a.tobytes() for a in ours()]:
            raise SystemExit(f"{size}, frame {k}: the two readbacks differ")
        window = np.empty(size[::-1], np.float32)
        GL.glReadPixels(0, 0, *size, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, window)
        for _ in range(repeat):
            times["theirs"].append(timed(theirs))
            times["ours"].append(timed(ours))
            times["convert theirs"].append(timed(pyrender_linear_depth, window, 2.0, 20.0))
            times["convert ours"].append(timed(linear_depth, window, 2.0, 20.0))
    return {name: statistics.median(values) * 1000 for name, values in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    renderer = PyrenderRenderer("osmesa")
    print("| size | render ms | pyrender readback ms | harness readback ms | ratio | "
          "depth conversion: pyrender ms | harness ms |")  # fmt: skip
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for size in SIZES:
        ms = measure(renderer, size, args.frames, args.repeat)
        print(
            f"| {size[0]}×{size[1]} | {ms['render']:.2f} | {ms['theirs']:.3f} | {ms['ours']:.3f} "
            f"| **{ms['theirs'] / ms['ours']:.2f}×** | {ms['convert theirs']:.3f} "
            f"| {ms['convert ours']:.3f} |"
        )


if __name__ == "__main__":
    main()

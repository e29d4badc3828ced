"""What the HTML report costs: building it for a run where everything fails, opening a big one.

    .venv/bin/python benchmarks/bench_report.py [--repeat R]

1. Every frame of the default suite failing: the goldens are copied and each
   frame's golden is perturbed (a 6×6 block of colour inverted at the image
   centre, and its depth moved by 0.01 there), then ``harness check`` runs
   against them (it keeps each failing frame's actual depth).  Prints the
   time to build the report, best of R, in the process that ran ``check``
   and as a fresh ``harness report`` process.
   Goal: ≤ 1 s.
2. A synthetic results file of 5,000 frames, 500 of them failing with the
   real evidence of part 1, 4,500 passing: prints its build time and the
   time headless Chromium (Debian's, /usr/bin/chromium) takes to reach
   DOMContentLoaded, best and median of R.  Goal: ≤ 2 s.
3. The passing path: the report that ``check`` writes when everything
   passes (no images), against the time of ``check`` itself.

Printed beside the ``check`` of the same run, as this shared machine's
load moves every absolute figure.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio

import harness.results.report.page as report_page
from harness.cli import main as harness
from harness.results.report import build_report, read_results
from harness.results.report.files import read_depth, read_rgb, write_rgb

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = "/usr/bin/chromium"


def write_depth(path: Path, depth: np.ndarray[Any, np.dtype[np.float32]]) -> None:
    height, width = depth.shape
    output = oiio.ImageOutput.create(str(path))
    spec = oiio.ImageSpec(width, height, 1, oiio.FLOAT)
    spec.channelnames = ("Z",)
    assert output is not None
    assert output.open(str(path), spec)
    assert output.write_image(np.ascontiguousarray(depth[..., None]))
    output.close()


def perturbed_goldens(target: Path) -> int:
    """Copy golden/ to ``target``, perturbing every frame; returns the number of frames."""
    shutil.copytree(ROOT / "golden", target)
    frames = 0
    for png in sorted(target.glob("*/*.png")):
        color = read_rgb(png)
        depth_path = png.with_suffix(".depth.exr")
        depth = read_depth(depth_path)
        assert color is not None
        assert depth is not None
        cy, cx = color.shape[0] // 2, color.shape[1] // 2
        block = (slice(cy - 3, cy + 3), slice(cx - 3, cx + 3))
        color[block] = 255 - color[block]
        depth[block] = np.where(depth[block] > 0, depth[block] + 0.01, 0)
        write_rgb(png, color)
        write_depth(depth_path, depth)
        frames += 1
    return frames


def quiet(argv: list[str]) -> int:
    with contextlib.redirect_stdout(io.StringIO()):
        return harness(argv)


def best_of(repeat: int, work: Any) -> list[float]:
    """Wall-clock seconds of each of ``repeat`` runs."""
    return [timed(work)[0] for _ in range(repeat)]


def timed(work: Any) -> tuple[float, float]:
    """Wall-clock and CPU seconds of one run (CPU: this process, less moved by the load)."""
    wall, cpu = time.perf_counter(), time.process_time()
    work()
    return time.perf_counter() - wall, time.process_time() - cpu


def synthetic(out: Path, target: Path, frames: int, failing: int) -> Path:
    """A results file of ``frames`` frames, every ``frames // failing``-th failing with
    the evidence of a real failure from ``out`` (copied in under the synthetic name)."""
    document = json.loads((out / "results.json").read_text())
    failures = [f for s in document["scenes"] for f in s["frames"] if f["status"] == "fail"]
    passing = {**failures[0], "status": "pass", "message": "", "fast_path": True}
    passing["evidence"] = {"golden": None, "actual": None, "diff": None}
    scenes: list[dict[str, Any]] = []
    every = frames // failing
    for index in range(frames):
        scene = f"scene{index // 500:02d}"
        if not scenes or scenes[-1]["scene"] != scene:
            scenes.append({"scene": scene, "script": f"scenes/{scene}.py", "error": "",
                           "notes": [], "updated": None, "frames": [], "checks": []})  # fmt: skip
        name = f"f{index:05d}"
        record = {**passing, "scene": scene, "frame": name}
        if index % every == 0:
            real = failures[(index // every) % len(failures)]
            source = out / real["scene"]
            folder = target / scene
            folder.mkdir(parents=True, exist_ok=True)
            for kind in ("actual.png", "expected.png", "diff.png", "actual.depth.exr"):
                shutil.copy(source / f"{real['frame']}.{kind}", folder / f"{name}.{kind}")
            golden = target / "golden" / scene / f"{name}.png"
            golden.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(real["evidence"]["golden"], golden)
            shutil.copy(Path(real["evidence"]["golden"]).with_suffix(".depth.exr"),
                        golden.with_suffix(".depth.exr"))  # fmt: skip
            record = {**real, "scene": scene, "frame": name, "evidence": {
                "golden": str(golden), "actual": str(folder / f"{name}.actual.png"),
                "diff": str(folder / f"{name}.diff.png")}}  # fmt: skip
        scenes[-1]["frames"].append(record)
    document["scenes"] = scenes
    path = target / "results.json"
    path.write_text(json.dumps(document))
    return path


def dom_content_loaded(page: Path, repeat: int) -> list[float]:
    from playwright.sync_api import sync_playwright

    times = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM)
        for _ in range(repeat):
            tab = browser.new_page()
            tab.goto(page.as_uri(), wait_until="domcontentloaded")
            times.append(
                tab.evaluate(
                    "performance.getEntriesByType('navigation')[0].domContentLoadedEventEnd"
                )
                / 1000
            )
            tab.close()
        browser.close()
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch)
        frames = perturbed_goldens(work / "golden")
        out = work / "out"
        suite = ["--scenes", str(ROOT / "scenes"), "--golden", str(work / "golden")]

        def failing_check() -> None:
            assert quiet(["check", *suite, "--out", str(out)]) == 1

        checked_failing = best_of(args.repeat, failing_check)
        files = [read_results(out)]
        summary = files[0].document["summary"]["frames"]
        assert summary["fail"] == frames, summary
        builds = [timed(lambda: build_report(files, out)) for _ in range(args.repeat)]
        built, built_cpu = [w for w, _ in builds], [c for _, c in builds]
        page = out / "index.html"
        fresh = best_of(
            args.repeat,
            lambda: subprocess.run(
                [sys.executable, "-m", "harness", "report", str(out), "--out", str(out)],
                check=True, capture_output=True,
            ),
        )  # fmt: skip
        print(f"1. default suite, all {frames} frames failing (every card has clusters and depth):")
        print(
            f"   build in the check process   best {min(built):.3f} s wall, "
            f"{min(built_cpu):.3f} s CPU  (goal <= 1 s); "
            f"{min(built) / min(checked_failing):.2f}× the check that failed "
            f"(best {min(checked_failing):.3f} s, its report included)"
        )
        print(f"   `harness report`, fresh      best {min(fresh):.3f} s  (imports included)")
        print(f"   page {page.stat().st_size / 1e3:.0f} kB")

        big = synthetic(out, work / "big", 5000, 500)
        big_files = [read_results(big)]
        big_built = best_of(max(1, args.repeat // 2), lambda: build_report(big_files, big.parent))
        big_page = big.parent / "index.html"
        loaded = dom_content_loaded(big_page, args.repeat)
        print("2. synthetic 5,000 frames, 500 failing with real evidence, 4,500 passing:")
        print(f"   build                        best {min(big_built):.3f} s")
        print(
            f"   Chromium DOMContentLoaded    best {min(loaded):.3f} s, "
            f"median {statistics.median(loaded):.3f} s  (goal <= 2 s); "
            f"page {big_page.stat().st_size / 1e6:.1f} MB"
        )

        passing = work / "passing"
        real = ["--scenes", str(ROOT / "scenes"), "--golden", str(ROOT / "golden")]
        checked = best_of(args.repeat, lambda: quiet(["check", *real, "--out", str(passing)]))
        passing_files = [read_results(passing)]

        def cold_build() -> None:  # as a check process pays it: a fresh environment, whose
            # templates load from jinja2's bytecode cache, as a second check's do
            report_page._environment.cache_clear()
            build_report(passing_files, passing)

        passes = best_of(args.repeat, cold_build)
        print("3. passing path: default suite, every frame passing:")
        print(
            f"   harness check (report included) best {min(checked):.3f} s; "
            f"its report alone best {min(passes) * 1e3:.1f} ms "
            f"({min(passes) / min(checked):.1%} of check)"
        )


if __name__ == "__main__":
    main()

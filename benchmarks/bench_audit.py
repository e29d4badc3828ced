"""What the audit costs: ``update`` (which audits every frame) against ``check`` (which does not).

    .venv/bin/python benchmarks/bench_audit.py [--repeat R]

On the default suite (``scenes/``), alternating, best of R: ``check`` against
the committed goldens, ``update`` of an unchanged copy of them (nothing is
written, so the difference is the audit), and the audit alone (one cube-mask
render and up to six perturbed renders per frame, each judged by the frame's
tolerance).  Prints seconds and the ratios to ``check``.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from harness.judge.audit import audit_frame
from harness.render.renderer import render_frames, shared_renderer
from harness.run.runner import run_check, run_update
from harness.scene.loader import Suite, load_suite
from harness.store.golden import GoldenStore

ROOT = Path(__file__).resolve().parent.parent


def seconds(work: Callable[[], object]) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def audit_only(suite: Suite) -> tuple[int, int]:
    """Audit every frame; returns (frames, perturbed renders)."""
    renderer = shared_renderer("osmesa")
    frames = renders = 0
    for loaded in suite.scenes:
        for rendered in render_frames(loaded.scene, renderer):
            primary = rendered.frame.representations[0]
            audit = audit_frame(
                loaded.scene,
                rendered.frame,
                rendered.transforms[primary],
                rendered.images[primary],
                renderer,
            )
            frames += 1
            renders += sum(not s.by_construction for s in audit.sensitivity)
    return frames, renders


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    suite = load_suite(ROOT / "scenes")
    renderer = shared_renderer("osmesa")
    with tempfile.TemporaryDirectory() as scratch:
        golden = Path(scratch) / "golden"
        shutil.copytree(ROOT / "golden", golden)
        store, copy = GoldenStore(ROOT / "golden"), GoldenStore(golden)
        check = update = audit = float("inf")
        for _ in range(args.repeat):
            check = min(check, seconds(lambda: run_check(suite, [], store, renderer, None)))
            update = min(update, seconds(lambda: run_update(suite, [], copy, renderer)))
            audit = min(audit, seconds(lambda: audit_only(suite)))
        assert run_update(suite, [], copy, renderer).exit_code == 0
        frames, renders = audit_only(suite)
    print(f"{frames} frames, {renders} perturbed renders + {frames} masks; best of {args.repeat}")
    print("| | wall s | / check |")
    print("| --- | ---: | ---: |")
    print(f"| `check` | {check:.2f} | 1.00 |")
    print(f"| `update` (unchanged tree, audits each frame) | {update:.2f} | {update / check:.2f} |")
    print(f"| the audit alone, primary renders included | {audit:.2f} | {audit / check:.2f} |")
    print(f"| audit per frame | {1000 * (update - check) / frames:.1f} ms | |")


if __name__ == "__main__":
    main()

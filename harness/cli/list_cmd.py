"""List the scenes, each with its description's first line, their frames, and broken scripts.

With ``--frames``, each frame also shows what its golden's audit recorded:
perturbations it cannot see by construction, and the scene's exemption.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from harness.cli._common import add_suite_arguments, load_selected
from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.results.oneline import one_line

if TYPE_CHECKING:
    from harness.store.golden import Manifest


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_suite_arguments(parser)
    parser.add_argument("--frames", action="store_true", help="also list every frame")


def run(args: argparse.Namespace) -> int:
    suite = load_selected(args.scenes, [], args.backend)
    for loaded in suite.scenes:
        scene = loaded.scene
        representations = sorted({r for f in scene.frames for r in f.representations})
        width, height = scene.size
        summary = scene.description.strip().partition("\n")[0]
        print(
            f"{scene.name:<14} {len(scene.frames):>3} frames  "
            f"{len(scene.resolved_checks):>3} checks  "
            f"{width}x{height}  {loaded.script}  [{', '.join(representations)}]"
            + (f"  {summary}" if summary else "")
        )
        if args.frames:
            manifest = _manifest(args.golden, scene.name)
            for frame in scene.frames:
                print(
                    f"    {frame.name:<24} {type(frame).__name__}: "
                    f"{', '.join(frame.representations)}"
                )
                entry = manifest.frames.get(frame.name) if manifest else None
                audit = entry.audit if entry else {}
                for perturbation, reason in audit.get("insensitive", {}).items():
                    print(f"        insensitive to {perturbation}: {reason}")
                if frame.name in scene.exempt:
                    print(f"        exempt: {scene.exempt[frame.name]}")
    for failure in suite.failures:
        print(one_line(f"{failure.name:<14} ERROR  {failure.message}"))
    return EXIT_FAILED if suite.failures else EXIT_OK


def _manifest(golden: Path, scene: str) -> Manifest | None:
    """The scene's manifest; the golden store (and numpy) load only for ``--frames``."""
    from harness.errors import GoldenError
    from harness.store.golden import GoldenStore

    try:
        return GoldenStore(golden).manifest(scene)
    except GoldenError:
        return None  # `check` reports it; listing goes on

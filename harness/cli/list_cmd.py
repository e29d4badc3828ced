"""List the scenes, each with its description's first line, their frames, and broken scripts.

Each scene's line counts its frames and checks: the checks are the default
agreement of every representation with the frame's primary one, less the
frames the scene exempts from it (agreement_exempt), plus the scene's own.
With --frames, each frame also shows what its golden's audit recorded (the
perturbations no render could show), and the scene's exemptions of it, each
with its reason. Name scenes to list only those.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from harness.cli._common import add_suite_arguments, load_selected
from harness.errors import printable
from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.results.oneline import one_line

if TYPE_CHECKING:
    from harness.store.golden import Manifest


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected", nargs="*", metavar="SCENE", help="scenes to list (default: all)"
    )
    add_suite_arguments(parser)
    parser.add_argument(
        "--frames",
        action="store_true",
        help="also list every frame, with what its audit recorded and its exemptions",
    )


def run(args: argparse.Namespace) -> int:
    suite = load_selected(args.scenes, args.scenes_selected, args.backend)
    selected = set(args.scenes_selected)
    for loaded in suite.scenes:
        scene = loaded.scene
        if selected and scene.name not in selected:
            continue
        representations = sorted({r for f in scene.frames for r in f.representations})
        width, height = scene.size
        summary = scene.description.strip().partition("\n")[0]
        waived = len(scene.agreement_exempt)
        exempted = f"{waived} frame" if waived == 1 else f"{waived} frames"
        print(
            one_line(
                f"{scene.name:<14} {len(scene.frames):>3} frames  "
                f"{len(scene.resolved_checks):>3} checks  "
                f"{width}x{height}  {printable(loaded.script)}  [{', '.join(representations)}]"
                + (f"  agreement exempt: {exempted}" if waived else "")
                + (f"  {summary}" if summary else "")
            )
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
                details = [
                    f"insensitive to {perturbation}: {reason}"
                    for perturbation, reason in audit.get("insensitive", {}).items()
                ]
                if frame.name in scene.exempt:
                    details.append(f"exempt: {scene.exempt[frame.name]}")
                if frame.name in scene.agreement_exempt:
                    details.append(f"agreement exempt: {scene.agreement_exempt[frame.name]}")
                for detail in details:
                    print(f"        {one_line(detail)}")
    failures = [f for f in suite.failures if not selected or f.name in selected]
    for failure in failures:
        print(one_line(f"{printable(failure.name):<14} ERROR  {failure.message}"))
    return EXIT_FAILED if failures else EXIT_OK


def _manifest(golden: Path, scene: str) -> Manifest | None:
    """The scene's manifest; the golden store (and numpy) load only for --frames."""
    from harness.errors import GoldenError
    from harness.store.golden import GoldenStore

    try:
        return GoldenStore(golden).manifest(scene)
    except GoldenError:
        return None  # `check` reports it; listing goes on

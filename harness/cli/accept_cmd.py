"""Promote the renders a check left in its out folder to goldens, after verifying them.

Each kept render's SHA-256 is checked against the folder's results.json; a
frame whose checks failed in that run is refused, and so is a scene whose
goldens came from another renderer unless --force is given.  Nothing is
written unless everything selected can be; goldens change atomically, as
with update.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli._common import add_scenes_argument, invocation
from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.run.invocation import DEFAULT_GOLDEN


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenes_argument(parser)
    parser.add_argument(
        "selected",
        nargs="*",
        metavar="SCENE[/FRAME]",
        help="scenes or single frames to accept (default: every failing or missing frame)",
    )
    parser.add_argument(
        "--from",
        dest="source",
        type=Path,
        required=True,
        metavar="DIR",
        help="the --out folder of a check run, or a zip of it (a downloaded CI artifact)",
    )
    parser.add_argument(
        "--golden",
        type=Path,
        default=DEFAULT_GOLDEN,
        metavar="DIR",
        help="golden images (default: golden)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="accept even when the run's renderer differs from the goldens'",
    )


def run(args: argparse.Namespace) -> int:
    from harness.run import accept

    with accept.opened(args.source) as folder:
        return _accept(args, folder)


def _accept(args: argparse.Namespace, folder: Path) -> int:
    from harness.render.render_process import render_process
    from harness.results.model import summary_lines
    from harness.run import accept
    from harness.scene.loader import load_suite
    from harness.scene.selection import Selection
    from harness.store.golden import GoldenStore

    selection = Selection.parse(args.selected)
    document = accept.read_results(folder, args.source)
    store = GoldenStore(args.golden)
    force_hint = invocation(args).command(
        "accept", "--from", str(args.source), *args.selected, "--force", backend=False
    )
    backend = str(document["provenance"].get("backend", ""))
    planned = accept.plan(
        folder,
        document,
        selection,
        store,
        suite=load_suite(args.scenes),
        renderer=lambda: render_process(backend),
        force=args.force,
        force_hint=force_hint,
    )
    for note in planned.notes:
        print(f"NOTE    {note}")
    for refusal in planned.refusals:
        print(f"REFUSED {refusal}")
    if planned.refusals:
        print(
            f"accept: nothing written: {len(planned.refusals)} refused; "
            "name the frames to accept to leave the others out"
        )
        return EXIT_FAILED
    if not planned.candidates:
        print("accept: nothing to accept: no selected frame failed or was missing in that run")
        return EXIT_OK
    for line in summary_lines(accept.promote(planned, store)):
        print(line)
    return EXIT_OK

"""Regenerate golden images on purpose: only frames whose pixels changed are rewritten.

``SCENE/FRAME`` writes only that frame's golden; the frames its checks compare
it with are rendered too, and any failing check involving it refuses the update.
"""

from __future__ import annotations

import argparse

from harness.cli._common import add_suite_arguments, load_selected, print_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected",
        nargs="*",
        metavar="SCENE[/FRAME]",
        help="scenes or single frames to update (default: all)",
    )
    add_suite_arguments(parser)
    parser.add_argument(
        "--variant",
        action="store_true",
        help="keep these goldens as the --backend's own variant (golden/@BACKEND/), "
        "leaving the shared ones alone; check then judges that backend against it",
    )


def run(args: argparse.Namespace) -> int:
    from harness.golden import GoldenStore
    from harness.render import shared_renderer
    from harness.results import summary_lines
    from harness.runner import run_update
    from harness.selection import Selection
    from harness.variants import variant_store

    selection = Selection.parse(args.scenes_selected)
    suite = load_selected(args.scenes, selection.scenes, args.backend)
    for loaded in suite.scenes:
        selection.check_frames_exist(loaded.scene.name, [f.name for f in loaded.scene.frames])
    store = GoldenStore(args.golden)
    if args.variant:
        store = variant_store(store, args.backend)
    result = run_update(
        suite,
        selection.scenes,
        store,
        shared_renderer(args.backend),
        selection=selection,
    )
    print_report(result)
    for line in summary_lines(result):
        print(line)
    return result.exit_code

"""Regenerate golden images on purpose: only frames whose pixels changed are rewritten.

SCENE/FRAME writes only that frame's golden; the frames its checks compare it
with are rendered too, and any failing check involving it refuses the update.
Every frame is audited first (see harness audit): a frame the audit refuses,
or a check that fails, leaves the scene's goldens as they were.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from harness.cli._common import (
    add_output_arguments,
    add_parallel_arguments,
    add_suite_arguments,
    invocation,
    load_selected,
    print_report,
    progress_for,
)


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
    add_parallel_arguments(parser)
    add_output_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from harness.render.backend import select_backend
    from harness.render.render_process import render_process

    process = None
    if args.jobs == 1:  # the render process starts first: it imports pyrender while this one works
        select_backend(args.backend)
        process = render_process(args.backend)
    from harness.results.model import summary_lines
    from harness.run.dispatch import RunOptions, run_suite
    from harness.run.runner import run_update
    from harness.scene.selection import Selection
    from harness.store import journal
    from harness.store.golden import GoldenStore
    from harness.store.lock import command_line, golden_lock
    from harness.store.variants import variant_store

    selection = Selection.parse(args.scenes_selected)
    suite = load_selected(args.scenes, selection.scenes, args.backend, args.timeout)
    selection = selection.expanded(
        {loaded.scene.name: [f.name for f in loaded.scene.frames] for loaded in suite.scenes}
    )
    store = GoldenStore(args.golden)
    if args.variant:
        store = variant_store(store, args.backend)
    if process is not None:  # judged in this process, through the runner
        result = run_update(suite, selection.scenes, store, process, selection=selection)
    else:
        options = RunOptions(
            command="update",
            golden=store.root,
            out=None,
            backend=args.backend,
            jobs=args.jobs,
            timeout=args.timeout,
            hints=invocation(args),
            selection=selection,
            render_apart=True,
        )
        store.root.mkdir(parents=True, exist_ok=True)
        with golden_lock(store.root, command=command_line()):
            done = journal.recover(store.root)
            with progress_for(suite, selection.scenes, args.quiet) as progress:
                result = run_suite(
                    suite, selection.scenes, options, on_scene=progress.scene, on_unit=progress.unit
                )
        if done and result.scenes:
            first = result.scenes[0]
            scenes = (replace(first, notes=(*first.notes, *done)), *result.scenes[1:])
            result = replace(result, scenes=scenes)
    print_report(result, verbose=args.verbose, quiet=args.quiet)
    for line in summary_lines(result):
        print(line)
    return result.exit_code

"""Regenerate golden images on purpose: only frames whose pixels changed are rewritten."""

from __future__ import annotations

import argparse

from harness.cli._common import add_suite_arguments, load_selected, print_report
from harness.golden import GoldenStore
from harness.results import UpdateCounts
from harness.runner import run_update


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected", nargs="*", metavar="SCENE", help="scenes to update (default: all)"
    )
    add_suite_arguments(parser)


def run(args: argparse.Namespace) -> int:
    suite = load_selected(args.scenes, args.scenes_selected)
    result = run_update(suite, args.scenes_selected, GoldenStore(args.golden), args.backend)
    print_report(result)
    total = UpdateCounts()
    for scene in result.scenes:
        if scene.updated is not None:
            total += scene.updated
            c = scene.updated
            print(
                f"updated {scene.scene}: {c.added} added, {c.changed} changed, "
                f"{c.unchanged} unchanged, {c.removed} removed"
            )
    print(
        f"update: {total.added} added, {total.changed} changed, {total.unchanged} unchanged, "
        f"{total.removed} removed; {sum(s.failed for s in result.scenes)} scenes not written"
    )
    return result.exit_code

"""Regenerate golden images on purpose: only frames whose pixels changed are rewritten."""

from __future__ import annotations

import argparse

from harness.cli._common import add_suite_arguments, load_selected, print_report
from harness.golden import GoldenStore
from harness.render import shared_renderer
from harness.results import summary_lines
from harness.runner import run_update


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected", nargs="*", metavar="SCENE", help="scenes to update (default: all)"
    )
    add_suite_arguments(parser)


def run(args: argparse.Namespace) -> int:
    suite = load_selected(args.scenes, args.scenes_selected)
    result = run_update(
        suite, args.scenes_selected, GoldenStore(args.golden), shared_renderer(args.backend)
    )
    print_report(result)
    for line in summary_lines(result):
        print(line)
    return result.exit_code

"""Render every scene and compare each frame with its golden and across representations."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from harness.cli._common import add_suite_arguments, invocation, load_selected, print_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected", nargs="*", metavar="SCENE", help="scenes to check (default: all)"
    )
    add_suite_arguments(parser)
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("harness-out"),
        metavar="DIR",
        help="evidence and results.json (default: harness-out; emptied on every run)",
    )
    parser.add_argument(
        "--verify",
        action="store_true",
        help="decode and compare every golden even when its hashes match the manifest "
        "(the fast path trusts the manifest)",
    )


def run(args: argparse.Namespace) -> int:
    from harness.evidence import EvidenceFolder
    from harness.golden import GoldenStore
    from harness.render import shared_renderer
    from harness.report import build_report, read_results
    from harness.results import summary_lines, write_results
    from harness.runner import run_check

    suite = load_selected(args.scenes, args.scenes_selected, args.backend)
    evidence = EvidenceFolder(args.out, golden_root=args.golden)
    evidence.reset()
    result = run_check(
        suite,
        args.scenes_selected,
        GoldenStore(args.golden),
        shared_renderer(args.backend),
        evidence,
        hints=replace(invocation(args), out=args.out),
        verify=args.verify,
    )
    results_path = args.out / "results.json"
    write_results(result, results_path)
    print_report(result)
    for line in summary_lines(result):
        print(line)
    print(f"results: {results_path}")
    print(f"report: {build_report([read_results(args.out)], args.out)}")
    return result.exit_code

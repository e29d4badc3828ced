"""Build one HTML report from the results of one or several check runs."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "inputs",
        nargs="+",
        type=Path,
        metavar="DIR_OR_RESULTS_JSON",
        help="check output folders or their results.json files; merged into one report",
    )
    parser.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="where index.html is written"
    )
    parser.add_argument(
        "--self-contained",
        action="store_true",
        help="embed images, CSS and JS in the one HTML file",
    )


def run(args: argparse.Namespace) -> int:
    from harness.results.report import build_report, read_results

    files = [read_results(path) for path in args.inputs]
    page = build_report(files, args.out, self_contained=args.self_contained)
    print(f"report: {page}")
    return 0

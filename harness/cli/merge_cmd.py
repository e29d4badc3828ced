"""Merge the out folders of a sharded check (--shard K/N) into one results.json and report.

It prints what one unsharded check would have printed: each failing frame
or check as a headline with its details (why, metrics, evidence in the
merged folder, the accept command), the scenes' notes, then the summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli._common import print_lines
from harness.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folders", nargs="+", type=Path, metavar="DIR", help="shards' out folders")
    parser.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="the merged folder (emptied)"
    )
    parser.add_argument(
        "--golden",
        type=Path,
        default=Path("golden"),
        metavar="DIR",
        help="golden images, never written into (default: golden)",
    )


def run(args: argparse.Namespace) -> int:
    from harness.results.github import publish
    from harness.results.report import build_report, read_results
    from harness.results.text import document_report_lines
    from harness.run.evidence import EvidenceFolder
    from harness.run.merge import copy_evidence, merge, summary, write_merged

    for folder in args.folders:
        if folder.resolve() == args.out.resolve():
            raise UsageError(f"--out {args.out}: is one of the folders being merged")
    document = merge(args.folders, args.out)
    evidence = EvidenceFolder(args.out, golden_root=args.golden)
    evidence.reset()
    copied = copy_evidence(args.folders, args.out)
    path = write_merged(document, args.out)
    page = build_report([read_results(args.out)], args.out)
    print_lines(document_report_lines(document))
    print(summary(document))
    print(f"merged {len(args.folders)} folders, {copied} evidence files: {path}")
    print(f"report: {page}")
    publish(document, args.out, annotate=False)  # each shard's check annotated its own
    exit_code: int = document["exit_code"]
    return exit_code

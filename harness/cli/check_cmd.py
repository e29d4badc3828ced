"""Render every scene and compare each frame with its golden and across representations."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from harness.cli._common import (
    add_output_arguments,
    add_parallel_arguments,
    add_suite_arguments,
    invocation,
    load_selected,
    print_report,
    progress_for,
)

if TYPE_CHECKING:
    from harness.results.work import Shard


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
    add_parallel_arguments(parser)
    parser.add_argument(
        "--shard",
        type=_shard,
        metavar="K/N",
        help="check only part K of N of the work (merge the parts with harness merge)",
    )
    parser.add_argument("--junit", type=Path, metavar="PATH", help="also write JUnit XML")
    parser.add_argument(
        "--allow-orphans",
        action="store_true",
        help="note goldens that no frame claims without failing the run (default: they fail it)",
    )
    add_output_arguments(parser)


def _shard(text: str) -> Shard:
    from harness.results.work import Shard

    return Shard.parse(text)


def run(args: argparse.Namespace) -> int:
    from harness.run.jobs import worker_count

    process = None
    # The render process starts first: it imports pyrender while this one works (-j 0 may
    # turn out to be one process: harness.run.jobs).
    if args.jobs == 0 or worker_count(args.jobs) == 1:
        from harness.render.backend import select_backend
        from harness.render.render_process import render_process

        select_backend(args.backend)
        process = render_process(args.backend)
    from harness.judge.compare import import_metrics
    from harness.results.github import publish
    from harness.results.junit import write_junit
    from harness.results.model import summary_lines, write_results
    from harness.results.report import ResultsFile, build_report
    from harness.run.dispatch import RunOptions, run_suite
    from harness.run.evidence import EvidenceFolder

    if process is not None:  # while the child starts, not at the first measured frame
        import_metrics()
    suite = load_selected(args.scenes, args.scenes_selected, args.backend, args.timeout)
    evidence = EvidenceFolder(args.out, golden_root=args.golden)
    evidence.reset()
    options = RunOptions(
        command="check",
        golden=args.golden,
        out=args.out,
        backend=args.backend,
        jobs=args.jobs,
        timeout=args.timeout,
        shard=args.shard,
        hints=replace(invocation(args), out=args.out),
        verify=args.verify,
        allow_orphans=args.allow_orphans,
        render_apart=True,
    )
    with progress_for(suite, args.scenes_selected, args.quiet) as progress:
        result = run_suite(
            suite,
            args.scenes_selected,
            options,
            on_scene=progress.scene,
            on_unit=progress.unit,
            on_note=progress.note,
        )
    if process is not None and args.whole_process:  # nothing renders after the run: the
        process.close(wait=False)  # child's exit overlaps what follows; end_process reaps it
    results_path = args.out / "results.json"
    written = ResultsFile(path=results_path, document=write_results(result, results_path))
    if args.junit is not None:
        write_junit(result, args.junit)
    print_report(result, verbose=args.verbose, quiet=args.quiet)
    for orphan in result.orphans:
        print(f"NOTE    {orphan.note()}")
    for line in summary_lines(result):
        print(line)
    print(f"results: {results_path}")
    print(f"report: {build_report([written], args.out)}")
    publish(written.document, args.out)
    return result.exit_code

"""The ``harness`` command: a thin layer over the library.

Each subcommand is a small module with ``add_arguments(parser)`` and
``run(args) -> int``; the exit statuses are those of :mod:`harness.exit_codes`.

Subcommand modules import the library inside ``run``, not at the top: the
parser is built from every subcommand, so whatever they imported at the top
would load for every command (``harness list`` would load the renderer,
OpenImageIO and scikit-image's metrics).  Importing :mod:`harness.cli` loads
neither numpy nor anything that renders or reads images.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from harness import __version__
from harness.cli import (
    accept_cmd,
    audit_cmd,
    check_cmd,
    diff_cmd,
    list_cmd,
    merge_cmd,
    render_cmd,
    report_cmd,
    update_cmd,
)
from harness.errors import HarnessError, UpdateInterrupted
from harness.exit_codes import EXIT_FAILED, EXIT_OK, EXIT_UNUSABLE
from harness.render.heap import keep_freed_memory
from harness.results.oneline import one_line
from harness.run.invocation import program_as_invoked

COMMANDS = {
    "list": list_cmd,
    "check": check_cmd,
    "update": update_cmd,
    "accept": accept_cmd,
    "audit": audit_cmd,
    "render": render_cmd,
    "diff": diff_cmd,
    "merge": merge_cmd,
    "report": report_cmd,
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_UNUSABLE)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="harness", description="Offscreen rendering regression harness.")
    parser.add_argument("--version", action="version", version=f"harness {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, module in COMMANDS.items():
        doc = (module.__doc__ or "").strip()
        sub = commands.add_parser(name, help=doc.splitlines()[0], description=doc)
        module.add_arguments(sub)
        sub.set_defaults(handler=module.run)
    return parser


def console_main() -> NoReturn:
    """The ``harness`` command: :func:`main` on ``sys.argv`` as a process of its own."""
    run_as_process()


def run_as_process(program: str | None = None) -> NoReturn:
    """:func:`main` as the whole process (the ``harness`` command, ``python -m harness``):
    its heap keeps the memory it frees (:func:`~harness.render.heap.keep_freed_memory`), and it
    ends by :func:`end_process`."""
    keep_freed_memory()
    end_process(main(program=program, whole_process=True))


def end_process(status: int) -> NoReturn:
    """End the process with ``status`` once the output is flushed, skipping the
    interpreter's teardown, as mypy's ``hard_exit`` does.

    By then every file the command wrote is closed and every worker process
    joined; the render processes (:mod:`harness.render.render_process`) are ended
    and waited for here, so that their time counts as this process's.  What
    is left is freeing each object of pyrender, trimesh, scipy and the GL
    context one by one, and the garbage collector's last passes over them,
    which nothing needs (what that costs: ``docs/performance.md``).  Under a
    profiler or a coverage tracer (``python -m cProfile -m harness``) the
    process exits as usual, so that they write their data.
    :func:`main` itself returns (tests and embedding callers keep their
    interpreter).
    """
    if _watched():
        sys.exit(status)  # a profiler or coverage watches: it writes its data at exit
    rendering = sys.modules.get("harness.render.render_process")
    if rendering is not None:  # its children end with this process, and are waited for
        rendering.end_render_processes()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a reader that left, a closed stream
            stream.flush()
    os._exit(status)


def _watched() -> bool:
    """Whether a tracer or profiler is attached: ``sys.settrace``/``setprofile``, or a tool
    of ``sys.monitoring`` (Python 3.12+, where coverage and profilers may live instead)."""
    if sys.gettrace() is not None or sys.getprofile() is not None:
        return True
    monitoring = getattr(sys, "monitoring", None)
    return monitoring is not None and any(monitoring.get_tool(i) for i in range(6))


def main(
    argv: Sequence[str] | None = None, *, program: str | None = None, whole_process: bool = False
) -> int:
    """Run the command line ``argv`` (default: ``sys.argv[1:]``) and return the exit status.

    ``program`` is how the person invoked the harness, repeated in every hint
    (default: from ``sys.argv[0]``, see :func:`~harness.run.invocation.program_as_invoked`).
    ``whole_process``: the process ends with the command (:func:`run_as_process`), so
    what it starts need not outlive the command (``check`` lets its render process go
    as soon as its last render is done); otherwise the render process is kept for the
    next command in this process.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or EXIT_OK)
    args.program = program or program_as_invoked()
    args.whole_process = whole_process
    try:
        status: int = args.handler(args)
        return status
    except HarnessError as exc:
        print(one_line(f"harness {args.command}: {exc}"), file=sys.stderr)
        return EXIT_UNUSABLE
    except BrokenPipeError:  # e.g. `harness check | head`: the reader left
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keep the interpreter from re-raising
        return EXIT_FAILED
    except KeyboardInterrupt as exc:  # update says what it left; nothing else writes goldens
        state = exc.state() if isinstance(exc, UpdateInterrupted) else "goldens are unchanged"
        print(one_line(f"harness {args.command}: interrupted; {state}"), file=sys.stderr)
        return EXIT_UNUSABLE
    except (Exception, SystemExit) as exc:  # an exit from inside a command is never a pass
        if args.debug:
            raise
        print(
            one_line(
                f"harness {args.command}: internal error: {type(exc).__name__}: {exc} "
                "(run with --debug for the traceback)"
            ),
            file=sys.stderr,
        )
        return EXIT_UNUSABLE

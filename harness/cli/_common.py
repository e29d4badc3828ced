"""Options and helpers shared by the subcommands."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from harness.errors import UsageError, printable
from harness.render.backend import BACKENDS, default_backend, select_backend
from harness.results.oneline import one_line
from harness.run.invocation import DEFAULT_GOLDEN, DEFAULT_SCENES, Invocation
from harness.timeout import DEFAULT_TIMEOUT

if TYPE_CHECKING:
    from harness.cli.progress import Progress
    from harness.results.model import RunResult
    from harness.scene.loader import LoadedScene, Suite


def add_scenes_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scenes",
        type=Path,
        default=DEFAULT_SCENES,
        metavar="DIR",
        help="scene scripts (default: scenes)",
    )


def add_suite_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenes_argument(parser)
    add_golden_argument(parser)
    add_backend_argument(parser)


def add_golden_argument(
    parser: argparse.ArgumentParser, help_text: str = "golden images (default: golden)"
) -> None:
    parser.add_argument(
        "--golden", type=Path, default=DEFAULT_GOLDEN, metavar="DIR", help=help_text
    )


def add_backend_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default=default_backend(),
        help="OpenGL platform (default: $HARNESS_BACKEND or osmesa)",
    )


def add_parallel_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-j",
        "--jobs",
        type=_count,
        default=1,
        metavar="N",
        help="worker processes (default 1: render in this process; 0: one per core)",
    )
    parser.add_argument(
        "--timeout",
        type=_seconds,
        default=DEFAULT_TIMEOUT,
        metavar="SECONDS",
        help=f"a scene script's load, or a piece of a scene's work, that runs longer is "
        f"that scene's error (default {DEFAULT_TIMEOUT:g})",
    )


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0, got {text!r}")
    return value


def load_selected(
    scenes_dir: Path,
    names: list[str],
    backend: str | None = None,
    timeout: float | None = None,
) -> Suite:
    """Load the suite; unknown names, or no scenes at all, are usage errors.

    The OpenGL platform of ``backend`` is chosen first, so that a script that
    imports OpenGL gets the one the harness renders with.  A script that runs
    longer than ``timeout`` seconds is a failure to load.
    """
    if backend is not None:
        select_backend(backend)
    from harness.scene.loader import load_suite

    suite = load_suite(scenes_dir, timeout)
    known = set(suite.names) | {f.name for f in suite.failures}
    unknown = [n for n in names if n not in known]
    for name in unknown:
        _frame_named(suite, name)
    if unknown:
        listed = ", ".join(map(printable, sorted(known))) or "none"
        raise UsageError(f"unknown scene {', '.join(map(repr, unknown))}; known scenes: {listed}")
    if not known:
        raise UsageError(f"{printable(scenes_dir)}: no scene scripts (*.py) found")
    return suite


def _frame_named(suite: Suite, word: str) -> None:
    """A ``SCENE/FRAME`` word given where only scenes are taken: an unknown frame is named
    with the frames its scene has; a known one is told to name its scene."""
    scene, slash, frame = word.partition("/")
    loaded = suite.get(scene) if slash else None
    if loaded is None:
        return
    frames = [f.name for f in loaded.scene.frames]
    if frame not in frames:
        raise UsageError(
            f"unknown frame {frame!r} in scene {scene!r} ({word!r}); "
            f"its frames: {', '.join(frames)}"
        )
    raise UsageError(
        f"{word!r}: this command takes whole scenes; name the scene, {scene!r} "
        "(SCENE/FRAME is for update and accept)"
    )


def find_scene(suite: Suite, name: str) -> LoadedScene:
    """The scene ``name`` of a suite loaded by :func:`load_selected`; its load failure raises."""
    loaded = suite.get(name)
    if loaded is not None:
        return loaded
    failure = suite.failure(name)
    raise UsageError(failure.message if failure else f"unknown scene {name!r}")


def invocation(args: argparse.Namespace) -> Invocation:
    """The program and suite options of this command line, for the hints it prints."""
    return Invocation(
        program=args.program,
        scenes=getattr(args, "scenes", DEFAULT_SCENES),
        golden=getattr(args, "golden", DEFAULT_GOLDEN),
        backend=getattr(args, "backend", ""),
    )


def add_output_arguments(parser: argparse.ArgumentParser) -> None:
    loudness = parser.add_mutually_exclusive_group()
    loudness.add_argument(
        "-q", "--quiet", action="store_true", help="print only failures and the summary"
    )
    loudness.add_argument(
        "-v", "--verbose", action="store_true", help="also print the table of measured checks"
    )


def print_report(run: RunResult, *, verbose: bool = False, quiet: bool = False) -> None:
    """Each problem as a headline and indented details, the notes, then the measured checks."""
    from harness.results.text import report_lines

    print_lines(report_lines(run, verbose=verbose, quiet=quiet))


def print_lines(lines: list[str]) -> None:
    """Each line as one line, a detail line keeping its indent."""
    for line in lines:
        indent = line[: len(line) - len(line.lstrip(" "))]
        print(indent + one_line(line))


def progress_for(suite: Suite, names: list[str], quiet: bool) -> Progress:
    from harness.cli.progress import Progress

    frames = sum(len(s.scene.frames) for s in suite.scenes if not names or s.scene.name in names)
    return Progress(frames, quiet=quiet)

"""Options and helpers shared by the subcommands."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from harness.backend import BACKENDS, default_backend, select_backend
from harness.errors import UsageError
from harness.invocation import DEFAULT_GOLDEN, DEFAULT_SCENES, Invocation
from harness.oneline import one_line

if TYPE_CHECKING:
    from harness.loader import LoadedScene, Suite
    from harness.results import RunResult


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


def load_selected(scenes_dir: Path, names: list[str], backend: str | None = None) -> Suite:
    """Load the suite; unknown names, or no scenes at all, are usage errors.

    The OpenGL platform of ``backend`` is chosen first, so that a script that
    imports OpenGL gets the one the harness renders with.
    """
    if backend is not None:
        select_backend(backend)
    from harness.loader import load_suite

    suite = load_suite(scenes_dir)
    known = set(suite.names) | {f.name for f in suite.failures}
    unknown = [n for n in names if n not in known]
    if unknown:
        listed = ", ".join(sorted(known)) or "none"
        raise UsageError(f"unknown scene {', '.join(map(repr, unknown))}; known scenes: {listed}")
    if not known:
        raise UsageError(f"{scenes_dir}: no scene scripts (*.py) found")
    return suite


def find_scene(suite: Suite, name: str) -> LoadedScene:
    """The scene ``name`` of a suite loaded by :func:`load_selected`; its load failure raises."""
    loaded = suite.get(name)
    if loaded is not None:
        return loaded
    failure = suite.failure(name)
    raise UsageError(failure.message if failure else f"unknown scene {name!r}")


def print_report(run: RunResult) -> None:
    """One line per problem and per measured pair, and the scenes' notes."""
    from harness.results import FAILING, Status

    for scene in run.scenes:
        if scene.error:
            print(one_line(f"ERROR   {scene.scene}: {scene.error}"))
        for frame in scene.frames:
            if frame.status in FAILING:
                print(one_line(frame.line()))
        for check in scene.checks:
            if check.status in FAILING or check.status == Status.MEASURED:
                print(one_line(check.line()))
        for note in scene.notes:
            print(one_line(f"NOTE    {scene.scene}: {note}"))


def invocation(args: argparse.Namespace) -> Invocation:
    """The program and suite options of this command line, for the hints it prints."""
    return Invocation(
        program=args.program,
        scenes=getattr(args, "scenes", DEFAULT_SCENES),
        golden=getattr(args, "golden", DEFAULT_GOLDEN),
        backend=getattr(args, "backend", ""),
    )

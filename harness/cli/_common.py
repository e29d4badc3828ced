"""Options and helpers shared by the subcommands."""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.backend import BACKENDS, default_backend
from harness.errors import UsageError
from harness.loader import LoadedScene, Suite, load_suite
from harness.results import FAILING, RunResult, Status


def add_suite_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scenes",
        type=Path,
        default=Path("scenes"),
        metavar="DIR",
        help="scene scripts (default: scenes)",
    )
    parser.add_argument(
        "--golden",
        type=Path,
        default=Path("golden"),
        metavar="DIR",
        help="golden images (default: golden)",
    )
    add_backend_argument(parser)


def add_backend_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default=default_backend(),
        help="OpenGL platform (default: $HARNESS_BACKEND or osmesa)",
    )


def load_selected(scenes_dir: Path, names: list[str]) -> Suite:
    """Load the suite; unknown names, or no scenes at all, are usage errors."""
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
    for loaded in suite.scenes:
        if loaded.scene.name == name:
            return loaded
    failure = next(f for f in suite.failures if f.name == name)
    raise UsageError(failure.message)


def print_report(run: RunResult) -> None:
    """One line per problem, then the summary."""
    for scene in run.scenes:
        if scene.error:
            print(f"ERROR   {scene.scene}: {scene.error}")
        for frame in scene.frames:
            if frame.status in FAILING:
                parts = [f"{frame.status.upper():<7} {frame.label}"]
                if frame.metrics is not None:
                    parts.append(frame.metrics.summary())
                if frame.message:
                    parts.append(frame.message)
                parts += [f"{k}={v}" for k, v in frame.evidence.to_dict().items() if v]
                print("  ".join(parts))
        for check in scene.checks:
            if check.status in FAILING or check.status == Status.MEASURED:
                parts = [f"{check.status.upper():<7} {check.label}"]
                if check.rotation_gap_deg is not None and not check.identical:
                    parts.append(f"rotation_gap={check.rotation_gap_deg:.4f}deg")
                if check.metrics is not None:
                    parts.append(check.metrics.summary())
                if check.message:
                    parts.append(check.message)
                parts += [f"{k}={v}" for k, v in check.evidence.to_dict().items() if v]
                print("  ".join(parts))
        for note in scene.notes:
            print(f"NOTE    {scene.scene}: {note}")

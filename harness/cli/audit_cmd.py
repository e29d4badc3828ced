"""Audit every frame: in view with a margin, big enough, and able to catch a small error.

The audit ``update`` runs before it writes goldens (see :mod:`harness.judge.audit`),
without writing anything.  Exit status 1 when a frame would be refused.
"""

from __future__ import annotations

import argparse

from harness.cli._common import add_backend_argument, add_scenes_argument, load_selected


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected", nargs="*", metavar="SCENE", help="scenes to audit (default: all)"
    )
    add_scenes_argument(parser)
    add_backend_argument(parser)


def run(args: argparse.Namespace) -> int:
    from harness.judge.audit import (
        MARGIN_PX,
        MIN_COVERAGE,
        SHIFT,
        TURN_DEG,
        audit_frame,
        scene_warnings,
    )
    from harness.render.renderer import render_frames, shared_renderer

    suite = load_selected(args.scenes, args.scenes_selected)
    renderer = shared_renderer(args.backend)
    refused = trusted = exempt = insensitive = 0
    for failure in suite.failures:
        if not args.scenes_selected or failure.name in args.scenes_selected:
            print(f"ERROR   {failure.name}: {failure.message}")
            refused += 1
    for loaded in suite.scenes:
        scene = loaded.scene
        if args.scenes_selected and scene.name not in args.scenes_selected:
            continue
        for warning in scene_warnings(scene):
            print(f"WARNING {scene.name}: {warning}")
        for rendered in render_frames(scene, renderer):
            if rendered.error:
                print(f"ERROR   {rendered.error}")
                refused += 1
                continue
            primary = rendered.frame.representations[0]
            audit = audit_frame(
                scene, rendered.frame, rendered.transforms[primary], rendered.images[primary],
                renderer,
            )  # fmt: skip
            insensitive += bool(audit.insensitive)
            label = f"{scene.name}/{audit.frame}"
            if audit.refused:
                refused += 1
                print(f"REFUSED {label}  {audit.refusal()}")
            elif audit.problems:
                exempt += 1
                print(f"EXEMPT  {label}  {'; '.join(audit.problems)}  (exempt: {audit.exempt})")
            else:
                trusted += 1
    print(
        f"audit: {trusted} frames trusted, {exempt} exempt, {refused} refused; "
        f"{insensitive} with perturbations "
        f"invisible by construction (margin {MARGIN_PX}px, coverage >= {MIN_COVERAGE:.0%}, "
        f"turns of {TURN_DEG}°, pivot shifts of {SHIFT})"
    )
    return 1 if refused else 0

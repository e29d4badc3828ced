"""Render one scene's frames to PNG files, without comparing anything."""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli._common import (
    add_backend_argument,
    add_golden_argument,
    add_scenes_argument,
    find_scene,
    load_selected,
)
from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.results.oneline import one_line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scene", metavar="SCENE")
    parser.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="folder for the PNG files: a new or empty one, or one render made (it is emptied)",
    )
    add_scenes_argument(parser)
    add_golden_argument(parser, help_text="golden images, never written into (default: golden)")
    parser.add_argument(
        "--all-representations",
        action="store_true",
        help="also write <frame>.<representation>.png for every representation",
    )
    add_backend_argument(parser)


def run(args: argparse.Namespace) -> int:
    from harness.files.image_files import write_png
    from harness.files.out_folder import claim_output_folder, reset_output_folder
    from harness.render.render_process import render_process
    from harness.render.renderer import render_frames

    renderer = render_process(args.backend)  # its child starts while the scene loads
    loaded = find_scene(load_selected(args.scenes, [args.scene], args.backend), args.scene)
    claim_output_folder(args.out, golden_root=args.golden)
    reset_output_folder(args.out)
    errors = written = 0
    for rendered in render_frames(loaded.scene, renderer):
        if rendered.error:
            print(one_line(f"ERROR   {rendered.error}"))
            errors += 1
            continue
        primary = rendered.frame.representations[0]
        for representation, image in rendered.images.items():
            if representation == primary:
                path = args.out / f"{rendered.frame.name}.png"
            elif args.all_representations:
                path = args.out / f"{rendered.frame.name}.{representation}.png"
            else:
                continue
            write_png(path, image.color)
            written += 1
    print(f"render: {written} images written to {args.out}; {errors} frames failed")
    return EXIT_FAILED if errors else EXIT_OK

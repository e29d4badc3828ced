"""Audit every frame: in view with a margin, big enough, and able to catch a small error.

This is the audit that update runs before it writes goldens, without writing
anything. A frame fails it when the cube comes too close to an edge of the
image, covers too little of it, or when a small turn or pivot shift of the
cube would still pass the scene's tolerance. Each frame that would be refused
gets a REFUSED line, each frame the scene exempts an EXEMPT line, and each
frame with perturbations that no render could show (a pivot shift along the
rotation axis, say; they are not rendered) a NOTE line naming them. With
--golden, a NOTE also names each golden whose manifest records no audit, or
another one. A POSE line per scene gives the worst agreement of the pose read
back from its frames' pixels with the pose their transforms describe: the
rotation's (or, with one face in view, its normal's) angle, and the centre's
distance from what the frame confines it to. Exit status 1 when a frame would
be refused.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from harness.cli._common import (
    add_backend_argument,
    add_golden_argument,
    add_scenes_argument,
    invocation,
    load_selected,
)
from harness.errors import printable
from harness.exit_codes import EXIT_FAILED, EXIT_OK
from harness.results.oneline import one_line

if TYPE_CHECKING:
    from harness.judge.audit import FrameAudit, PoseCheck
    from harness.store.golden import Manifest


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes_selected", nargs="*", metavar="SCENE", help="scenes to audit (default: all)"
    )
    add_scenes_argument(parser)
    add_golden_argument(
        parser,
        help_text="golden images, only read: each frame's recorded audit is compared with "
        "this one (default: golden)",
    )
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
    from harness.render.render_process import render_process
    from harness.render.renderer import render_frames

    renderer = render_process(args.backend)  # its child starts while the scenes load
    suite = load_selected(args.scenes, args.scenes_selected, args.backend)
    refused = trusted = exempt = invisible = 0
    for failure in suite.failures:
        if not args.scenes_selected or failure.name in args.scenes_selected:
            say("ERROR  ", f"{printable(failure.name)}: {failure.message}")
            refused += 1
    for loaded in suite.scenes:
        scene = loaded.scene
        if args.scenes_selected and scene.name not in args.scenes_selected:
            continue
        for warning in scene_warnings(scene):
            say("WARNING", f"{scene.name}: {warning}")
        manifest, unreadable = _manifest(args, scene.name)
        if unreadable:
            say("NOTE   ", f"{scene.name}: {unreadable}")
        poses: dict[str, PoseCheck] = {}
        for rendered in render_frames(scene, renderer):
            if rendered.error:
                say("ERROR  ", rendered.error)
                refused += 1
                continue
            primary = rendered.frame.representations[0]
            audit = audit_frame(
                scene, rendered.frame, rendered.transforms[primary], rendered.images[primary],
                renderer,
            )  # fmt: skip
            label = f"{scene.name}/{audit.frame}"
            if audit.pose is not None:
                poses[audit.frame] = audit.pose
            if audit.refused:
                refused += 1
                say("REFUSED", f"{label}  {audit.refusal()}")
            elif audit.problems:
                exempt += 1
                say("EXEMPT ", f"{label}  {'; '.join(audit.problems)}  (exempt: {audit.exempt})")
            else:
                trusted += 1
            if audit.insensitive:
                invisible += 1
                say("NOTE   ", f"{label}  {invisible_text(audit)}")
            recorded = _recorded_note(manifest, audit, invocation(args).command("update", label))
            if recorded:
                say("NOTE   ", f"{label}  {recorded}")
        if poses:
            say("POSE   ", f"{scene.name}: {worst_agreement(poses)}")
    shifts = "has pivot shifts" if invisible == 1 else "have pivot shifts"
    print(
        f"audit: {frames(trusted)} trusted, {exempt} exempt, {refused} refused; "
        f"{frames(invisible)} {shifts} that no render could show (the NOTE lines; not "
        f"rendered); every frame must stay {MARGIN_PX}px inside the edges, cover "
        f"{MIN_COVERAGE:.0%} of the image, fail turns of {TURN_DEG}° and pivot shifts "
        f"of {SHIFT}, and show the pose its transform describes (the POSE lines)"
    )
    return EXIT_FAILED if refused else EXIT_OK


def frames(count: int) -> str:
    return f"{count} frame" if count == 1 else f"{count} frames"


def say(tag: str, text: str) -> None:
    print(f"{tag} {one_line(text)}")


def worst_agreement(poses: dict[str, PoseCheck]) -> str:
    """``read back within 0.00011° (inside_045) and 1.7e-06 (outside_120) of the poses
    the transforms describe (allowed 0.001° and 0.0001); 31 frames show 3 faces, 17
    show 2``: a scene's worst rotation and centre, and how much its frames show."""
    angles = {
        f: p.agreement.angle_deg for f, p in poses.items() if p.agreement.angle_deg is not None
    }
    centres = {
        f: p.agreement.centre_error
        for f, p in poses.items()
        if p.agreement.centre_error is not None
    }
    if not angles or not centres:
        return "no frame shows the cube"
    angle_frame = max(angles, key=lambda f: angles[f])
    centre_frame = max(centres, key=lambda f: centres[f])
    tolerances = {(p.tolerance.rotation_deg, p.tolerance.centre) for p in poses.values()}
    allowed = " or ".join(f"{r:g}° and {c:g}" for r, c in sorted(tolerances))
    shown: dict[int, int] = {}
    for pose in poses.values():
        shown[len(pose.agreement.faces)] = shown.get(len(pose.agreement.faces), 0) + 1
    faces = ", ".join(
        f"{frames(count)} show{'s' if count == 1 else ''} {n} face{'s' if n != 1 else ''}"
        for n, count in sorted(shown.items(), reverse=True)
    )
    return (
        f"read back within {angles[angle_frame]:.2g}° ({angle_frame}) and "
        f"{centres[centre_frame]:.2g} ({centre_frame}) of the poses the transforms describe "
        f"(allowed {allowed}); {faces}"
    )


def invisible_text(audit: FrameAudit) -> str:
    """``no render could show pivot_z (not rendered): (I - R) delta = 0: …``: the frame's
    perturbations invisible by construction, grouped by their reason."""
    by_reason: dict[str, list[str]] = {}
    for perturbation, reason in audit.insensitive.items():
        by_reason.setdefault(reason, []).append(perturbation)
    return "; ".join(
        f"no render could show {', '.join(names)} (not rendered): {reason}"
        for reason, names in by_reason.items()
    )


def _manifest(args: argparse.Namespace, scene: str) -> tuple[Manifest | None, str]:
    """The scene's manifest under --golden, or why it cannot be read."""
    from harness.errors import GoldenError
    from harness.store.golden import GoldenStore

    try:
        return GoldenStore(args.golden).manifest(scene), ""
    except GoldenError as exc:
        return None, f"recorded audits not compared: {exc}"


def _recorded_note(manifest: Manifest | None, audit: FrameAudit, update: str) -> str:
    """What is wrong with the audit the frame's golden records, if anything; ``update``
    is the command that records this one."""
    entry = manifest.frames.get(audit.frame) if manifest is not None else None
    if entry is None:
        return ""
    hint = f"record this one with: {update}"
    if not entry.audit:
        return f"its golden's manifest entry records no audit; {hint}"
    fresh: dict[str, Any] = audit.to_manifest()
    if entry.audit != fresh:
        keys = sorted(k for k in {*entry.audit, *fresh} if entry.audit.get(k) != fresh.get(k))
        return (
            f"its golden's manifest entry records another audit ({', '.join(keys)} differ); {hint}"
        )
    return ""

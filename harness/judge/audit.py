"""The audit: can every frame fail?  A golden is worth what it can catch.

:func:`audit_frame` takes a frame, its transform, its render and a renderer, and gives a
:class:`FrameAudit`: is the cube in view (:data:`MARGIN_PX`) and big enough
(:data:`MIN_COVERAGE`), does the scene's tolerance catch it turned by :data:`TURN_DEG` or
with its pivot moved by :data:`SHIFT` (:func:`perturbations`), and does it show the pose its
transform describes (:func:`~harness.judge.pose.read_pose`).  ``update`` refuses a scene
with a frame found wanting unless the scene exempts it, ``harness audit`` writes nothing,
and :func:`scene_warnings` flags inputs that look like mistakes (``docs/internals.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from harness.geometry import matrices
from harness.geometry.rotations import AxisAngle, Euler
from harness.geometry.types import FloatArray
from harness.judge.compare import rejections
from harness.render.image import RenderedImage
from harness.render.renderer import CUBE, Renderer, RenderRequest, render_all
from harness.scene.frames import Frame, Interpolated
from harness.scene.scene import Scene

if TYPE_CHECKING:  # the pose is read where a frame is audited: a check never imports it
    from harness.judge.pose import Agreement, CubePose, PoseTolerance, ReadPose

__all__ = [
    "MARGIN_PX",
    "MIN_COVERAGE",
    "SHIFT",
    "TURN_DEG",
    "FrameAudit",
    "PoseCheck",
    "Sensitivity",
    "audit_frame",
    "perturbations",
    "scene_warnings",
    "warning_notes",
]

#: No cube pixel may lie closer than this to the image border.
MARGIN_PX = 2
#: The cube must cover at least this fraction of the frame.
MIN_COVERAGE = 0.02
#: The turn, in degrees, about each world axis through the pivot, that every frame must catch.
TURN_DEG = 0.1
#: The pivot shift, in scene units, along each world axis, that every frame must catch.
SHIFT = 0.005
#: A cube displacement below this (scene units) is zero: the shift is invisible by construction.
ZERO_DISPLACEMENT = 1e-9

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True, kw_only=True)
class Sensitivity:
    """One perturbation of a frame and whether the frame's tolerance rejected it."""

    perturbation: str  # "turn_x" ... "pivot_z"
    caught: bool
    by_construction: str = ""  # why it cannot be seen at all; then it is not rendered
    reasons: tuple[str, ...] = ()  # what the tolerance rejected it for


@dataclass(frozen=True, kw_only=True)
class PoseCheck:
    """The pose read back from a frame's render against the pose its transform describes,
    each in words (``shown``, ``described``) for the refusal that names them."""

    agreement: Agreement
    tolerance: PoseTolerance
    shown: str
    described: str

    @property
    def agrees(self) -> bool:
        return self.agreement.within(self.tolerance)

    def problem(self) -> str:
        """``pose: the render shows …, its transform describes … (rotation off by …)``."""
        return (
            f"pose: the render shows {self.shown}, its transform describes {self.described} "
            f"({_off_by(self.agreement, self.tolerance)}): a convention error the math "
            "paths share?"
        )


@dataclass(frozen=True, kw_only=True)
class FrameAudit:
    """Everything the audit found about one frame."""

    scene: str
    frame: str
    coverage: float
    margin_px: int  # the cube's smallest distance to the border; -1 when no cube is drawn
    sensitivity: tuple[Sensitivity, ...]
    exempt: str = ""
    agreement_exempt: str = ""  # why the frame's representations need not agree
    near_edges: tuple[str, ...] = ()  # the image edges closer to the cube than MARGIN_PX
    pose: PoseCheck | None = None  # None where the backend's frames are not read (a fake's)

    @property
    def problems(self) -> tuple[str, ...]:
        """Why the frame cannot be trusted, whether or not the scene exempts it."""
        found = []
        if self.margin_px < MARGIN_PX:
            found.append("no cube in view" if self.margin_px < 0 else self._clipped())
        if self.coverage < MIN_COVERAGE:
            found.append(
                f"too small: the cube covers {self.coverage:.2%} (needs {MIN_COVERAGE:.0%})"
            )
        missed = [
            s.perturbation for s in self.sensitivity if not s.caught and not s.by_construction
        ]
        if missed:
            found.append(f"insensitive to {', '.join(missed)} (its own tolerance passes them)")
        if self.pose is not None and not self.pose.agrees:
            found.append(self.pose.problem())
        return tuple(found)

    @property
    def refused(self) -> bool:
        return bool(self.problems) and not self.exempt

    @property
    def insensitive(self) -> dict[str, str]:
        """Perturbations invisible by construction, with the reason."""
        return {s.perturbation: s.by_construction for s in self.sensitivity if s.by_construction}

    def _clipped(self) -> str:
        """``clipped: the cube touches the left edge of the image (…)``."""
        if self.near_edges:
            plural = "s" if len(self.near_edges) > 1 else ""
            where = f"the {' and '.join(self.near_edges)} edge{plural} of the image"
        else:
            where = "an edge of the image"
        how = (
            f"touches {where}"
            if self.margin_px == 0
            else f"comes within {self.margin_px}px of {where}"
        )
        return f"clipped: the cube {how} (it must stay {MARGIN_PX}px inside every edge)"

    def refusal(self) -> str:
        problems = "; ".join(self.problems)
        return f"audit: {problems}; fix the scene or exempt {self.frame!r} with a reason"

    def to_manifest(self) -> dict[str, Any]:
        """What the manifest records: deterministic for the same pixels."""
        record: dict[str, Any] = {
            "coverage": round(self.coverage, 4),
            "margin_px": self.margin_px,
            "insensitive": self.insensitive,
        }
        if self.exempt:
            record["exempt"] = self.exempt
            record["problems"] = list(self.problems)
        if self.agreement_exempt:
            record["agreement_exempt"] = self.agreement_exempt
        return record


def perturbations(
    transform: FloatArray, pivot: tuple[float, float, float]
) -> dict[str, FloatArray | str]:
    """The six perturbed transforms of a frame, or for each, why it cannot be seen.

    ``transform`` is the frame's primary ``4×4`` transform, a rotation ``R``
    about ``pivot``.  A turn is ``rotation_about(E, pivot) @ transform`` with
    ``E`` the :data:`TURN_DEG` turn; a shift moves the cube by ``(I − R)·δ``.
    """
    result: dict[str, FloatArray | str] = {}
    for name, axis in AXES.items():
        turn = matrices.matrix_from_axis_angle(axis, TURN_DEG, degrees=True)
        result[f"turn_{name}"] = matrices.rotation_about(turn, pivot) @ transform
    rotation = transform[:3, :3]
    for name, axis in AXES.items():
        displacement = (np.eye(3) - rotation) @ (SHIFT * np.asarray(axis))
        if np.linalg.norm(displacement) < ZERO_DISPLACEMENT:
            result[f"pivot_{name}"] = (
                "(I - R) delta = 0: the rotation is the identity"
                if np.allclose(rotation, np.eye(3), atol=1e-12)
                else f"(I - R) delta = 0: delta along {name} lies on the rotation axis"
            )
        else:
            result[f"pivot_{name}"] = matrices.translation(displacement) @ transform
    return result


def audit_frame(
    scene: Scene, frame: Frame, transform: FloatArray, image: RenderedImage, renderer: Renderer
) -> FrameAudit:
    """Audit a frame whose primary image ``image`` was rendered from ``transform``.

    Costs one segmentation render, one render per perturbation that can be seen, and
    reading the pose back from ``image`` (a few milliseconds at 256²).
    """
    mask = renderer.segment(transform, frame.pivot, scene.size) == CUBE
    perturbed_transforms = perturbations(transform, frame.pivot)
    seen = [
        RenderRequest(perturbed, frame.pivot, scene.size)
        for perturbed in perturbed_transforms.values()
        if not isinstance(perturbed, str)
    ]
    moved_images = render_all(renderer, seen)  # in a render process, rendered ahead
    sensitivity = []
    for name, perturbed in perturbed_transforms.items():
        if isinstance(perturbed, str):
            sensitivity.append(
                Sensitivity(perturbation=name, caught=False, by_construction=perturbed)
            )
            continue
        moved = next(moved_images)
        reasons = rejections(moved, image, scene.tolerance)
        sensitivity.append(Sensitivity(perturbation=name, caught=bool(reasons), reasons=reasons))
    margin, near_edges = _margin(mask)
    return FrameAudit(
        scene=scene.name,
        frame=frame.name,
        coverage=float(mask.mean()),
        margin_px=margin,
        sensitivity=tuple(sensitivity),
        exempt=scene.exempt.get(frame.name, ""),
        agreement_exempt=scene.agreement_exempt.get(frame.name, ""),
        near_edges=near_edges,
        pose=pose_check(image, transform, renderer.backend),
    )


def pose_check(image: RenderedImage, transform: FloatArray, backend: str) -> PoseCheck | None:
    """The pose ``image`` shows against the one ``transform`` describes, by ``backend``'s
    tolerance (:data:`~harness.judge.pose.AGREEMENT`); ``None`` for a backend not named there."""
    from harness.judge.pose import AGREEMENT, agreement, cube_pose, read_pose, stage_camera

    tolerance = AGREEMENT.get(backend)
    if tolerance is None:
        return None
    read = read_pose(image.color, image.depth, camera=stage_camera(backend))
    known = cube_pose(transform)
    found = agreement(read, known)
    return PoseCheck(
        agreement=found,
        tolerance=tolerance,
        shown=_shown(read),
        described=_described(known, read),
    )


def _off_by(found: Agreement, tolerance: PoseTolerance) -> str:
    """``rotation off by 80.0000° (allowed 0.001°), centre off by 2.1e-06 (allowed 0.0001)``."""
    what = "rotation" if found.rotation_read == "rotation" else "face normal"
    parts = []
    if found.angle_deg is not None:
        parts.append(f"{what} off by {found.angle_deg:.4f}° (allowed {tolerance.rotation_deg:g}°)")
    if found.centre_error is not None:
        parts.append(f"centre off by {found.centre_error:.2g} (allowed {tolerance.centre:g})")
    return ", ".join(parts)


def _shown(read: ReadPose) -> str:
    """The pose a frame shows, in what it determines: ``the cube turned 40.0000° about
    (0.4364, 0.8729, 0.2182), centred at (0.1000, 0.0000, −0.2000)``."""
    if not read.faces:
        return "no face of the cube"
    if read.rotation is not None:
        turned = _turned(read.rotation.to_axis_angle())
    else:
        (face,) = read.faces
        turned = f"its {face.name} face facing {_vector(face.normal)} (the turn about it not shown)"
    if read.edge_segment is not None:
        start, end = read.edge_segment
        centred = f"centred on {_vector(start)}–{_vector(end)}"
    elif read.centre is not None:
        centred = f"centred at {_vector(read.centre)}"
    else:
        faces = " and ".join(face.name for face in read.faces)
        normals = "normals" if len(read.faces) > 1 else "normal"
        centred = f"its centre seen only along the {normals} of its {faces} face"
        centred += "s" if len(read.faces) > 1 else ""
    return f"the cube {turned}, {centred}" if read.rotation is not None else f"{turned}, {centred}"


def _described(known: CubePose, read: ReadPose) -> str:
    """The pose a transform describes, in the same words as :func:`_shown`."""
    words = f"the cube {_turned(known.rotation.to_axis_angle())}"
    if read.rotation is None and len(read.faces) == 1:
        (face,) = read.faces
        normal = known.rotation.rotate(_model_normal(face.name))
        words += f", its {face.name} face facing {_vector(np.asarray(normal))}"
    return f"{words}, centred at {_vector(known.centre)}"


def _turned(axis_angle: tuple[FloatArray, FloatArray]) -> str:
    axis, radians = axis_angle
    degrees = math.degrees(float(radians))
    return "not turned" if degrees == 0 else f"turned {degrees:.4f}° about {_vector(axis)}"


def _model_normal(face: str) -> FloatArray:
    """``"-y"`` → ``(0, −1, 0)``."""
    normal = np.zeros(3)
    normal["xyz".index(face[1])] = 1.0 if face[0] == "+" else -1.0
    return normal


def _vector(values: FloatArray) -> str:
    """``(0.4364, −0.8729, 0.0000)``: four decimals, a minus sign, no negative zero."""
    return "(" + ", ".join(_number(float(v)) for v in values) + ")"


def _number(value: float) -> str:
    text = f"{value:.4f}"
    if not text.startswith("-"):
        return text
    return "−" + text[1:] if text.strip("-0.") else text[1:]


def _margin(mask: np.ndarray) -> tuple[int, tuple[str, ...]]:
    """The smallest distance, in whole pixels, from a covered pixel to the border (-1 if
    none), and the edges of the image closer than :data:`MARGIN_PX` to one, nearest first.

    ``mask`` is ``(H, W)``, row 0 at the top of the image as it is written and shown.
    """
    rows, columns = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return -1, ()
    height, width = mask.shape
    distances = {
        "top": int(rows[0]),
        "bottom": int(height - 1 - rows[-1]),
        "left": int(columns[0]),
        "right": int(width - 1 - columns[-1]),
    }
    near = sorted(
        (edge for edge, d in distances.items() if d < MARGIN_PX), key=lambda edge: distances[edge]
    )
    return min(distances.values()), tuple(near)


def scene_warnings(scene: Scene) -> list[str]:
    """Inputs that look like mistakes: radians, unrelated twins, empty interpolations."""
    warnings = []
    angles = [a for frame in scene.frames for a in _angles(frame)]
    if angles and all(abs(a) <= 2 * math.pi for a in angles) and any(a != int(a) for a in angles):
        warnings.append(
            "every angle is within ±2π and some are not whole numbers: "
            "angles are in degrees; were these radians?"
        )
    warnings += _unrelated_twins(scene)
    for frame in scene.frames:
        if isinstance(frame, Interpolated) and _same_orientation(frame):
            warnings.append(f"{frame.name}: the interpolation's start and end are the same")
    return warnings


def warning_notes(scene: Scene) -> tuple[str, ...]:
    """:func:`scene_warnings` as a scene result's notes."""
    return tuple(f"warning: {warning}" for warning in scene_warnings(scene))


def _angles(frame: Frame) -> list[float]:
    rotations = [
        getattr(frame, name, None) for name in ("rotation", "start", "end", "first", "then")
    ]
    angles: list[float] = []
    for rotation in rotations:
        if isinstance(rotation, AxisAngle):
            angles.append(float(rotation.angle))
        elif isinstance(rotation, Euler):
            angles += [float(rotation.x), float(rotation.y), float(rotation.z)]
    return angles


def _same_orientation(frame: Interpolated) -> bool:
    try:
        return bool(frame.start.quaternion().same_orientation(frame.end.quaternion()))
    except (ValueError, TypeError, ArithmeticError):
        return False  # bad inputs are the frame's error, reported when it renders


def _unrelated_twins(scene: Scene) -> list[str]:
    """Groups of frames with identical transforms and pivots that no chain of checks connects."""
    group = {frame.name: frame.name for frame in scene.frames}

    def root(name: str) -> str:
        while group[name] != name:
            name = group[name]
        return name

    for check in scene.resolved_checks:
        group[root(check.first.frame)] = root(check.second.frame)
    transforms: list[tuple[str, FloatArray]] = []
    for frame in scene.frames:  # the marker shows the pivot: a different pivot is a different image
        try:
            primary = frame.transforms()[frame.representations[0]]
            transforms.append((frame.name, np.append(primary.ravel(), frame.pivot)))
        except (ValueError, TypeError, ArithmeticError):
            continue
    warnings, seen = [], set()
    for i, (name, transform) in enumerate(transforms):
        if name in seen:
            continue
        twins = [name] + [
            other
            for other, t in transforms[i + 1 :]
            if other not in seen and np.allclose(t, transform, rtol=0, atol=1e-12)
        ]
        seen.update(twins)
        if len({root(t) for t in twins}) > 1:
            warnings.append(
                f"frames {', '.join(twins)} have identical transforms and pivots and no check "
                "relates them: a duplicate, or a missing agree()?"
            )
    return warnings

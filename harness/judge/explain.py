"""Why a frame failed: which inputs changed since its golden, which object moved, and the
turn and shift that separate the render's pose from the golden's.

:func:`explain_failure` takes a failing frame's render, its golden, the recorded and
current inputs, and gives an :class:`Explanation`, computed only for a frame that failed.
:meth:`Explanation.text` is the CLI line's clause; ``results.json`` carries it beside the
typed fields.  How inputs are named and poses compared: ``docs/internals.md``, "Why a frame failed".
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from harness.geometry.types import FloatArray
from harness.judge.compare import classify
from harness.render.image import RenderedImage
from harness.render.renderer import CUBE, MARKER, Labels, Renderer
from harness.scene.frames import Frame
from harness.scene.recorded import NotRebuildable, frame_from_inputs
from harness.scene.tolerance import Tolerance

if TYPE_CHECKING:  # read where a frame fails: a passing check never imports it
    from harness.judge.pose import PoseTolerance, ReadPose

ABSENT = "absent"


class Moved(StrEnum):
    """Which objects the differing pixels belong to."""

    CUBE = "cube"
    MARKER = "pivot marker"
    BOTH = "cube and pivot marker"
    NEITHER = "neither object"


@dataclass(frozen=True, kw_only=True)
class InputChange:
    """One input leaf whose recorded value differs from the current one."""

    path: str
    recorded: Any  # a JSON value, or None when the leaf was not recorded
    current: Any  # a JSON value, or None when the leaf is gone

    def text(self) -> str:
        return f"{self.path} {_shown(self.recorded)} → {_shown(self.current)}"

    def to_dict(self) -> dict[str, Any]:
        return {"path": self.path, "recorded": self.recorded, "current": self.current}


Vector3 = tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class PoseChange:
    """The turn and the shift from the golden's pose to the render's, both read back from
    their pixels.

    ``angle_deg`` is the angle of q_actual · q_golden⁻¹ and ``axis`` its unit
    world axis, ``None`` below :data:`~harness.judge.pose.AXIS_MIN_DEG`;
    ``centre_offset`` is actual − golden (world, scene units), ``None`` where
    either image leaves its centre unknown along an edge, and ``offset_bound``
    bounds the error two-face views add to it.  ``tolerance`` is the audit's:
    within it, the render shows the golden's pose (:attr:`same_pose`); beyond
    it, a pose difference is found (:attr:`differs`).
    ``matches_frame`` names another frame of the scene (``"spin/inside_030"``)
    whose golden's pose the render shows, "" where none does.
    """

    angle_deg: float
    axis: Vector3 | None
    centre_offset: Vector3 | None
    offset_bound: float
    tolerance: PoseTolerance
    matches_frame: str = ""

    @property
    def turned(self) -> bool:
        """Turned by more than the audit allows."""
        return self.angle_deg > self.tolerance.rotation_deg

    @property
    def moved(self) -> bool:
        """Its centre moved by more than the audit allows (and the two-face views' bound)."""
        if self.centre_offset is None:
            return False
        return math.hypot(*self.centre_offset) > self.tolerance.centre + self.offset_bound

    @property
    def differs(self) -> bool:
        """A pose difference is found: turned or moved beyond the audit's tolerance."""
        return self.turned or self.moved

    @property
    def same_pose(self) -> bool:
        """The golden's pose, within the audit's tolerance: orientation and centre both."""
        return not self.turned and self._centre() == "unmoved"

    def text(self) -> str:
        """``the render shows the cube turned 0.50° about (0.30, −0.80, 0.52) and its centre
        moved by (0.003, 0.000, −0.004) from the golden's pose``, and whose pose it shows."""
        rotation, centre = f"{self.tolerance.rotation_deg:g}°", f"{self.tolerance.centre:g}"
        if self.same_pose:
            return (
                f"the render shows the cube in the golden's pose (within {rotation} and {centre})"
            )
        moved = self._centre()
        if self.turned:
            about = _vector(self.axis, 2) if self.axis else "an axis that cannot be told,"
            text = f"the render shows the cube turned {_degrees(self.angle_deg)} about {about}"
            if moved == "unmoved":
                text += f" from the golden's pose, its centre unmoved (within {centre})"
            elif moved:
                text += f" and its centre {moved} from the golden's pose"
            else:
                text += " from the golden's pose"
        elif moved:
            text = (
                f"the render shows the cube's centre {moved} from the golden's pose, "
                f"its orientation the golden's (within {rotation})"
            )
        else:
            text = f"the render shows the cube in the golden's orientation (within {rotation})"
        if not moved:
            text += "; its centre cannot be compared"
        if self.matches_frame:
            text += f"; it shows the pose of {self.matches_frame}'s golden"
        return text

    def _centre(self) -> str:
        """``"unmoved"``, ``"moved by (0.003, 0.000, −0.004)"`` (with ``±`` the bound where two-face
        views leave more than the tolerance), or ``""`` where it cannot be compared."""
        if self.centre_offset is None:
            return ""
        if math.hypot(*self.centre_offset) <= self.tolerance.centre:
            return "unmoved"
        moved = f"moved by {_vector(self.centre_offset, _decimals(self))}"
        if self.offset_bound > self.tolerance.centre:
            moved += f" (±{self.offset_bound:.1g} along an edge)"
        return moved

    def to_dict(self) -> dict[str, Any]:
        return {
            "angle_deg": self.angle_deg,
            "axis": None if self.axis is None else list(self.axis),
            "centre_offset": None if self.centre_offset is None else list(self.centre_offset),
            "offset_bound": self.offset_bound,
            "same_pose": self.same_pose,
            "matches_frame": self.matches_frame or None,
        }


def _degrees(angle: float) -> str:
    """``0.50°``, ``12.00°``; below a tenth of a degree two significant digits (``0.0042°``)."""
    return f"{angle:.2f}°" if angle >= 0.1 else f"{angle:.2g}°"


def _decimals(change: PoseChange) -> int:
    """Decimals enough for the centre's largest move to show a significant digit: three
    (``0.003``) unless the move is smaller (``0.0005``), six at most."""
    assert change.centre_offset is not None
    largest = max(abs(v) for v in change.centre_offset)
    return max(3, min(6, -math.floor(math.log10(largest)))) if largest > 0 else 3


def _vector(values: Vector3, decimals: int) -> str:
    """``(0.30, −0.80, 0.52)``: a minus sign, no negative zero."""
    shown = []
    for value in values:
        text = f"{value:.{decimals}f}"
        negative = text.startswith("-") and text.strip("-0.")
        shown.append("−" + text[1:] if negative else text.lstrip("-"))
    return "(" + ", ".join(shown) + ")"


@dataclass(frozen=True, kw_only=True)
class Explanation:
    """What changed for a failing frame: its inputs, the renderer, and which objects moved.

    ``inputs_recorded`` is false when the manifest holds no inputs for the frame;
    ``cube_pixels`` and ``marker_pixels`` count the failing pixels (colour,
    coverage or depth) of each object, by :func:`moved_objects`'s rule (a
    pixel may count for both).  ``pose`` is the difference of the two
    images' poses, ``None`` unless both show their rotation.
    """

    inputs_recorded: bool
    inputs_changed: tuple[InputChange, ...] = ()
    provenance_changed: tuple[str, ...] = ()
    moved: Moved = Moved.NEITHER
    cube_pixels: int = 0
    marker_pixels: int = 0
    pose: PoseChange | None = None

    def text(self) -> str:
        """``inputs changed: …`` or ``inputs unchanged: …``, the pose, the renderer, what
        moved."""
        posed = self.pose is not None and self.pose.differs
        if not self.inputs_recorded:
            parts = ["inputs not recorded in the manifest"]
        elif self.inputs_changed:
            parts = ["inputs changed: " + "; ".join(c.text() for c in self.inputs_changed)]
        elif posed:
            parts = ["inputs unchanged: the pose differs, so the difference comes from the code"]
        else:
            parts = ["inputs unchanged: the difference comes from the code or the renderer"]
        if self.pose is not None:
            parts.append(self.pose.text())
        if self.provenance_changed:
            parts.append("renderer differs: " + "; ".join(self.provenance_changed))
        parts.append(f"moved: {self.moved}" + self._counts())
        return "; ".join(parts)

    def _counts(self) -> str:
        """`` (pixels failing on colour, coverage or depth: 594 on the cube, 6 on the pivot
        marker)``: what the numbers count, said with them; ``""`` when none fails."""
        counts = {Moved.CUBE: self.cube_pixels, Moved.MARKER: self.marker_pixels}
        on = [f"{count} on the {name}" for name, count in counts.items() if count]
        if not on:
            return ""
        return f" (pixels failing on colour, coverage or depth: {', '.join(on)})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "text": self.text(),
            "inputs_recorded": self.inputs_recorded,
            "inputs_changed": [c.to_dict() for c in self.inputs_changed],
            "provenance_changed": list(self.provenance_changed),
            "moved": str(self.moved),
            "cube_pixels": self.cube_pixels,
            "marker_pixels": self.marker_pixels,
            "pose": None if self.pose is None else self.pose.to_dict(),
        }


def input_changes(recorded: Mapping[str, Any], current: Mapping[str, Any]) -> list[InputChange]:
    """Every leaf that differs, in the order the recorded inputs list them (new leaves last)."""
    old = dict(_leaves(_as_json(recorded)))
    new = dict(_leaves(_as_json(current)))
    changes = []
    for path in [*old, *(p for p in new if p not in old)]:
        before, after = old.get(path), new.get(path)
        if not _same(before, after):
            changes.append(InputChange(path=path, recorded=before, current=after))
    return changes


def moved_objects(
    actual: RenderedImage,
    golden: RenderedImage,
    tolerance: Tolerance,
    actual_labels: Labels,
    golden_labels: Labels | None,
) -> tuple[Moved, int, int]:
    """Which objects the pixels that fail the comparison belong to, and how many of each.

    The rule: a failing pixel (colour or coverage differs, or depth alone is
    out of tolerance: :func:`~harness.judge.compare.classify`) belongs to every
    object that either image shows there, so the union of the two images'
    object masks decides.  The actual image's masks come from its
    segmentation render.  The golden's come from the segmentation of the
    frame its recorded inputs describe (``golden_labels``), rebuilt with
    today's code; when that is not possible (``None``: no inputs recorded,
    or a kind this harness does not know) the golden's coverage stands in:
    a pixel the golden covers where the actual shows background is given to
    the actual object nearest to it.
    """
    classes = classify(actual, golden, tolerance)
    failing = classes.differing | classes.depth_only
    if golden_labels is None:
        golden_labels = _nearest_object(actual_labels, covered=golden.depth > 0)
    cube = failing & ((actual_labels == CUBE) | (golden_labels == CUBE))
    marker = failing & ((actual_labels == MARKER) | (golden_labels == MARKER))
    cube_pixels, marker_pixels = int(cube.sum()), int(marker.sum())
    moved = {
        (True, True): Moved.BOTH,
        (True, False): Moved.CUBE,
        (False, True): Moved.MARKER,
        (False, False): Moved.NEITHER,
    }[(cube_pixels > 0, marker_pixels > 0)]
    return moved, cube_pixels, marker_pixels


def explain_failure(
    *,
    actual: RenderedImage,
    actual_labels: Labels,
    golden: RenderedImage,
    tolerance: Tolerance,
    recorded_inputs: Mapping[str, Any] | None,
    current_inputs: Mapping[str, Any],
    renderer: Renderer,
    frame_name: str,
    provenance_changed: tuple[str, ...] = (),
    scene_name: str = "",
    golden_transforms: Mapping[str, FloatArray] | None = None,
) -> Explanation:
    """The :class:`Explanation` of a frame whose ``actual`` render failed against ``golden``.

    ``golden_transforms`` holds the primary transform of each frame's golden in
    the scene (:func:`golden_transforms`), by frame name: a render showing one
    of the others' poses is said to (:attr:`PoseChange.matches_frame`).
    """
    from harness.judge.pose import AGREEMENT

    golden_labels = None
    if recorded_inputs:
        try:
            frame = frame_from_inputs(frame_name, recorded_inputs)
            transform = frame.transforms()[frame.representations[0]]
            golden_labels = renderer.segment(transform, frame.pivot, golden.size)
        except (NotRebuildable, ValueError, TypeError, ArithmeticError):
            golden_labels = None
    moved, cube_pixels, marker_pixels = moved_objects(
        actual, golden, tolerance, actual_labels, golden_labels
    )
    return Explanation(
        inputs_recorded=bool(recorded_inputs),
        inputs_changed=tuple(input_changes(recorded_inputs or {}, current_inputs)),
        provenance_changed=provenance_changed,
        moved=moved,
        cube_pixels=cube_pixels,
        marker_pixels=marker_pixels,
        pose=pose_change(
            actual,
            golden,
            AGREEMENT.get(renderer.backend),
            backend=renderer.backend,
            others={
                f"{scene_name}/{name}": transform
                for name, transform in (golden_transforms or {}).items()
                if name != frame_name
            },
        ),
    )


def pose_change(
    actual: RenderedImage,
    golden: RenderedImage,
    tolerance: PoseTolerance | None,
    *,
    others: Mapping[str, FloatArray],
    backend: str = "osmesa",
) -> PoseChange | None:
    """The difference of the two images' poses, read back from their pixels; ``None``
    without a ``tolerance`` (a backend whose frames are not read) or where either image
    shows too little of the cube for its rotation.  ``others`` holds other goldens'
    transforms by label: the first whose pose the render shows is named."""
    from harness.judge.pose import agreement, cube_pose, pose_difference

    if tolerance is None:
        return None
    mine, theirs = _read(actual, backend), _read(golden, backend)
    if mine is None or theirs is None or mine.rotation is None or theirs.rotation is None:
        return None
    difference = pose_difference(mine, theirs)
    assert difference.angle_deg is not None  # both rotations are known
    change = PoseChange(
        angle_deg=difference.angle_deg,
        axis=None if difference.axis is None else _triple(difference.axis),
        centre_offset=(
            None if difference.centre_offset is None else _triple(difference.centre_offset)
        ),
        offset_bound=difference.offset_bound,
        tolerance=tolerance,
    )
    if not change.differs:
        return change
    for label, transform in others.items():
        if agreement(mine, cube_pose(transform)).within(tolerance):
            return replace(change, matches_frame=label)
    return change


def golden_transforms(
    recorded: Mapping[str, Mapping[str, Any] | None], frames: Iterable[Frame]
) -> dict[str, FloatArray]:
    """Each golden's primary transform by frame name: rebuilt from the inputs its manifest
    recorded (``recorded``, by frame name), else the current frame's (``frames``); a
    frame neither gives is left out.  In the order the manifest lists them, then the
    frames'."""
    current = {frame.name: frame for frame in frames}
    found: dict[str, FloatArray] = {}
    for name in [*recorded, *(n for n in current if n not in recorded)]:
        try:
            inputs = recorded.get(name)
            frame = frame_from_inputs(name, inputs) if inputs else current[name]
            found[name] = frame.transforms()[frame.representations[0]]
        except (KeyError, NotRebuildable, ValueError, TypeError, ArithmeticError):
            continue
    return found


def _read(image: RenderedImage, backend: str) -> ReadPose | None:
    """The image's pose as ``backend`` draws the stage (the goldens judged by their own
    backend's rule are taken to be its too), ``None`` where its depth is not the stage's."""
    from harness.judge.pose import read_pose, stage_camera

    try:
        return read_pose(image.color, image.depth, camera=stage_camera(backend))
    except ValueError:
        return None


def _triple(values: FloatArray) -> Vector3:
    x, y, z = (float(v) for v in values)
    return x, y, z


def _nearest_object(labels: Labels, *, covered: NDArray[np.bool_]) -> Labels:
    """``labels`` where they name an object; elsewhere, where ``covered``, the nearest one's."""
    from scipy import ndimage

    objects = labels > 0
    if not objects.any():
        return labels
    _, (rows, columns) = ndimage.distance_transform_edt(~objects, return_indices=True)
    nearest: Labels = labels[rows, columns]
    return np.where(objects | ~covered, labels, nearest).astype(np.uint8)


def _as_json(values: Mapping[str, Any]) -> Any:
    """The values as the manifest stores them (tuples become lists, numpy scalars numbers)."""
    return json.loads(json.dumps(values, default=_plain))


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _leaves(value: Any, path: str = "") -> Iterator[tuple[str, Any]]:
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list):
        vector = len(value) == 3 and all(_is_number(v) for v in value)
        names = "xyz" if vector else [str(i) for i in range(len(value))]
        for name, item in zip(names, value, strict=True):
            yield from _leaves(item, f"{path}.{name}" if path else name)
    else:
        yield path, value


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _same(first: Any, second: Any) -> bool:
    if _is_number(first) and _is_number(second):
        both_nan = math.isnan(first) and math.isnan(second)
        return bool(first == second or both_nan)
    return bool(first == second and type(first) is type(second))


def _shown(value: Any) -> str:
    """A leaf as a person reads it: ``10``, ``10.5``, ``0.03``, ``ZXY``, ``absent``."""
    if value is None:
        return ABSENT
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return str(int(value)) if value.is_integer() and abs(value) < 1e16 else repr(value)
    return str(value)

"""Why a frame failed: which inputs changed since its golden, and which object moved.

Computed only for a frame that failed (the passing path costs nothing), and
said in the same words everywhere: :meth:`Explanation.text` is the CLI line's
clause, and ``results.json`` carries it beside the typed fields.

**Inputs.**  The manifest records each frame's ``inputs()``; they are compared
with the scene's current ones leaf by leaf.  A leaf is named by its dotted
path: dictionary keys, and list items by index (``.0``, ``.1``, …) except in a
list of exactly three numbers, a 3-vector, whose items are ``.x``, ``.y``,
``.z`` (``pivot.z``, ``axis_angle.axis.x``).  Numbers compare by value
(``10`` equals ``10.0``) and print in their shortest exact form; a leaf on one
side only shows ``absent`` on the other.

**What moved.**  See :func:`moved_objects`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harness.judge.compare import classify
from harness.render.image import RenderedImage
from harness.render.renderer import CUBE, MARKER, Labels, Renderer
from harness.scene.recorded import NotRebuildable, frame_from_inputs
from harness.scene.tolerance import Tolerance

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


@dataclass(frozen=True, kw_only=True)
class Explanation:
    """What changed for a failing frame: its inputs, the renderer, and which objects moved.

    ``inputs_recorded`` is false when the manifest holds no inputs for the frame;
    ``cube_pixels`` and ``marker_pixels`` count the failing pixels (colour,
    coverage or depth) of each object, by :func:`moved_objects`'s rule (a
    pixel may count for both).
    """

    inputs_recorded: bool
    inputs_changed: tuple[InputChange, ...] = ()
    provenance_changed: tuple[str, ...] = ()
    moved: Moved = Moved.NEITHER
    cube_pixels: int = 0
    marker_pixels: int = 0

    def text(self) -> str:
        """``inputs changed: …`` or ``inputs unchanged: …``, the renderer, what moved."""
        if not self.inputs_recorded:
            parts = ["inputs not recorded in the manifest"]
        elif self.inputs_changed:
            parts = ["inputs changed: " + "; ".join(c.text() for c in self.inputs_changed)]
        else:
            parts = ["inputs unchanged: the difference comes from the code or the renderer"]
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
) -> Explanation:
    """The :class:`Explanation` of a frame whose ``actual`` render failed against ``golden``."""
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
    )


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

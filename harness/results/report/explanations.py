"""Why a failing frame differs, as ``check`` recorded it, shaped for the report.

``check`` writes each failing frame's ``explanation``: one line of text (the console
line's words), the inputs that changed between the manifest and the scene, the renderer's
provenance differences, which objects the differing pixels belong to, and the turn and
shift between the golden's pose and the render's (``pose``, where both images showed
theirs).  The report shows them; it decides nothing.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, kw_only=True)
class InputChange:
    path: str  # a dotted path into the frame's inputs, e.g. ``pivot.z``
    recorded: str
    current: str


@dataclass(frozen=True, kw_only=True)
class PoseView:
    """The recorded pose difference: its figures, and each as the card shows it."""

    angle_deg: float
    centre_error: float | None  # the length of the centre's move; None: not compared
    offset_bound: float  # how far off two-face views may leave that length
    turn: str  # ``1.0001°``
    axis: str  # ``(0.436, 0.873, 0.218)``; "" where the angle is too small for one
    centre_offset: str  # ``(0.0003, −0.0011, 0.0033) ± 0.0064``; "" where not compared
    matches_frame: str = ""  # ``scene/frame`` whose golden's pose the render shows
    matches_id: str = ""  # that frame's card, where the report has it


@dataclass(frozen=True, kw_only=True)
class ExplanationView:
    text: str
    inputs: tuple[InputChange, ...] = ()
    provenance: tuple[str, ...] = ()
    pose: PoseView | None = None


def explanation_view(record: Any) -> ExplanationView | None:
    """The view of a record's ``explanation``; ``None`` when it has none."""
    if not isinstance(record, dict) or not record.get("text"):
        return None
    changes = record.get("inputs_changed") or []
    return ExplanationView(
        text=str(record["text"]),
        inputs=tuple(
            InputChange(
                path=str(change.get("path", "")),
                recorded=_value(change.get("recorded")),
                current=_value(change.get("current")),
            )
            for change in changes
            if isinstance(change, dict)
        ),
        provenance=tuple(str(p) for p in record.get("provenance_changed") or ()),
        pose=pose_view(record.get("pose")),
    )


def pose_view(record: Any) -> PoseView | None:
    """The view of an explanation's ``pose``; ``None`` where it has none (or not the shape
    ``results.json`` declares: a report shows what it can)."""
    if not isinstance(record, dict) or not _number(record.get("angle_deg")):
        return None
    axis, offset = _vector(record.get("axis")), _vector(record.get("centre_offset"))
    bound = float(record["offset_bound"]) if _number(record.get("offset_bound")) else 0.0
    shown = ""
    if offset is not None:
        shown = "(" + ", ".join(_signed(v, 4) for v in offset) + ")"
        shown += f" ± {bound:.2g}" if bound else ""
    matches = record.get("matches_frame")
    return PoseView(
        angle_deg=float(record["angle_deg"]),
        centre_error=None if offset is None else math.hypot(*offset),
        offset_bound=bound,
        turn=f"{float(record['angle_deg']):.4g}°",
        axis="" if axis is None else "(" + ", ".join(_signed(v, 3) for v in axis) + ")",
        centre_offset=shown,
        matches_frame=str(matches) if isinstance(matches, str) else "",
    )


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _vector(value: Any) -> tuple[float, float, float] | None:
    if not isinstance(value, list) or len(value) != 3 or not all(_number(v) for v in value):
        return None
    x, y, z = (float(v) for v in value)
    return x, y, z


def _signed(value: float, decimals: int) -> str:
    """``−0.001`` with a minus sign; no negative zero."""
    text = f"{value:.{decimals}f}"
    return "−" + text[1:] if text.startswith("-") and text.strip("-0.") else text.lstrip("-")


def _value(value: Any) -> str:
    """A recorded input as JSON writes it (``10.5``, ``"ZXY"``, ``[1, 0, 0]``, ``null``)."""
    return json.dumps(value, ensure_ascii=False)

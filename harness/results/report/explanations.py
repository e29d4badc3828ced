"""Why a failing frame differs, as ``check`` recorded it, shaped for the report.

``check`` writes each failing frame's ``explanation``: one line of text (the
same words as the console line), the inputs that changed between the
manifest and the scene, the renderer's provenance differences, and which
objects the differing pixels belong to.  The report shows them; it decides
nothing.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, kw_only=True)
class InputChange:
    path: str  # a dotted path into the frame's inputs, e.g. ``pivot.z``
    recorded: str
    current: str


@dataclass(frozen=True, kw_only=True)
class ExplanationView:
    text: str
    inputs: tuple[InputChange, ...] = ()
    provenance: tuple[str, ...] = ()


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
    )


def _value(value: Any) -> str:
    """A recorded input as JSON writes it (``10.5``, ``"ZXY"``, ``[1, 0, 0]``, ``null``)."""
    return json.dumps(value, ensure_ascii=False)

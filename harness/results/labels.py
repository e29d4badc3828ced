"""How a result is named to a person, from a typed result or from its record in
``results.json`` alike: a frame as ``scene/frame``, a check as ``scene: first
expect second`` (``spin: a:quaternion agree a:matrix``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def frame_label(scene: str, frame: str) -> str:
    return f"{scene}/{frame}"


def check_name(first: object, expect: object, second: object) -> str:
    """A check within its scene: ``a:quaternion agree a:matrix``."""
    return f"{first} {expect} {second}"


def check_label(scene: str, first: object, expect: object, second: object) -> str:
    return f"{scene}: {check_name(first, expect, second)}"


def record_label(record: Mapping[str, Any]) -> str:
    """The label of a frame's or a check's record in ``results.json``."""
    if "frame" in record:
        return frame_label(record["scene"], record["frame"])
    return check_label(record["scene"], record["first"], record["expect"], record["second"])

"""How far an image may be from its reference and still pass: a scene's ``tolerance``
and ``agreement``, and what judges every frame and check (:mod:`harness.judge.compare`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["Tolerance"]


@dataclass(frozen=True, kw_only=True)
class Tolerance:
    """How far an image may be from its reference and still pass."""

    color_threshold: int = 8
    max_differing_pixels: int = 0
    max_depth_error: float = 1e-4

    def __post_init__(self) -> None:
        if not 0 <= self.color_threshold <= 255:
            raise ValueError(f"color_threshold: expected 0-255, got {self.color_threshold!r}")
        if self.max_differing_pixels < 0:
            raise ValueError(
                f"max_differing_pixels: expected >= 0, got {self.max_differing_pixels!r}"
            )
        if not self.max_depth_error >= 0:
            raise ValueError(f"max_depth_error: expected >= 0, got {self.max_depth_error!r}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

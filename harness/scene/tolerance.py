"""How far an image may be from its reference and still pass: a scene's ``tolerance``
and ``agreement``, and what judges every frame and check (:mod:`harness.judge.compare`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["Tolerance"]


@dataclass(frozen=True, kw_only=True)
class Tolerance:
    """How far an image may be from its reference and still pass.

    The rule that applies it is :mod:`harness.judge.compare`'s.

    Parameters
    ----------
    color_threshold : int, default 8
        A pixel differs when a colour channel is off by more than this many
        levels of 255 (or geometry covers it in one image only); 0 to 255.
    max_differing_pixels : int, default 0
        The most pixels that may differ; at least 0.
    max_depth_error : float, default 1e-4
        The most the depth may differ where both images have geometry, in
        scene units; at least 0.

    Raises
    ------
    ValueError
        If a value is out of its range (NaN included, for ``max_depth_error``).
    """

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
        """The three values by name, as a golden manifest records them.

        Returns
        -------
        values : dict
            ``{"color_threshold": ..., "max_differing_pixels": ..., "max_depth_error": ...}``.
        """
        return asdict(self)

"""A rendered frame: colour and depth, with the hashes the golden fast path uses."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, eq=False)
class RenderedImage:
    """``color`` is ``(H, W, 3) uint8`` RGB; ``depth`` is ``(H, W) float32``, the
    distance along the view axis in scene units, 0 where nothing was drawn."""

    color: NDArray[np.uint8]
    depth: NDArray[np.float32]

    def __post_init__(self) -> None:
        h, w = self.depth.shape
        if self.color.shape != (h, w, 3) or self.color.dtype != np.uint8:
            raise ValueError(
                f"color: expected ({h}, {w}, 3) uint8, got {self.color.shape} {self.color.dtype}"
            )
        if self.depth.dtype != np.float32:
            raise ValueError(f"depth: expected float32, got {self.depth.dtype}")

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)``."""
        return self.depth.shape[1], self.depth.shape[0]

    @cached_property
    def color_sha256(self) -> str:
        return _sha256(self.color)

    @cached_property
    def depth_sha256(self) -> str:
        return _sha256(self.depth)

    def same_pixels(self, other: RenderedImage) -> bool:
        """Bit-identical colour and depth (compared directly: cheaper than hashing both)."""
        return bool(
            np.array_equal(self.color, other.color) and np.array_equal(self.depth, other.depth)
        )


def _sha256(array: NDArray[np.generic]) -> str:
    """SHA-256 of the array's shape, dtype and C-order bytes."""
    digest = hashlib.sha256(f"{array.shape}{array.dtype.str}".encode())
    digest.update(np.ascontiguousarray(array).data)
    return digest.hexdigest()

"""A rendered frame: colour and depth, with the hashes the golden fast path uses."""

from __future__ import annotations

import hashlib
from concurrent.futures import Future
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
        return self._hashes()[0]

    @cached_property
    def depth_sha256(self) -> str:
        return self._hashes()[1]

    def hash_in_background(self) -> None:
        """Start hashing both images on the byte thread (:mod:`harness.render.background`); the
        two hash properties then wait for it instead of hashing."""
        from harness.render import background

        self.__dict__[_PENDING] = background.submit(self._hash_both)

    def __getstate__(self) -> dict[str, object]:
        """Pickled (a worker's renders go to the parent) with its hashes done, not pending."""
        state = dict(self.__dict__)
        if state.pop(_PENDING, None) is not None:
            state["color_sha256"], state["depth_sha256"] = self._hashes()
        return state

    def _hashes(self) -> tuple[str, str]:
        pending: Future[tuple[str, str]] | None = self.__dict__.get(_PENDING)
        return self._hash_both() if pending is None else pending.result()

    def _hash_both(self) -> tuple[str, str]:
        return _sha256(self.color), _sha256(self.depth)

    def same_pixels(self, other: RenderedImage) -> bool:
        """Bit-identical colour and depth (compared directly: cheaper than hashing both;
        at once where the two share their arrays)."""
        if self.color is other.color and self.depth is other.depth:
            return True
        return bool(
            np.array_equal(self.color, other.color) and np.array_equal(self.depth, other.depth)
        )


_PENDING = "_pending_hashes"  # in the instance's __dict__, beside the cached properties


def _sha256(array: NDArray[np.generic]) -> str:
    """SHA-256 of the array's shape, dtype and C-order bytes."""
    digest = hashlib.sha256(f"{array.shape}{array.dtype.str}".encode())
    digest.update(np.ascontiguousarray(array).data)
    return digest.hexdigest()

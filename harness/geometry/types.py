"""Array types shared across the package.

``FloatArray`` is a float64 numpy array; its shape is given where it is used,
e.g. ``(..., 4)`` for quaternions in ``(w, x, y, z)`` order, ``(..., 3, 3)``
for rotation matrices and ``(4, 4)`` for homogeneous transforms.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloatArray", "Vector"]

FloatArray = NDArray[np.float64]

#: A point or direction in scene units, ``(x, y, z)``.
Vector = tuple[float, float, float]

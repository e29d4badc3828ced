"""Input checks shared by the quaternion and matrix paths.

This module knows arrays, not rotations: it imports nothing from the rest of
the package but :mod:`harness.geometry.types`, so :mod:`harness.geometry.matrices`
can use it and stay independent of :mod:`harness.geometry.quaternion`.  Every
failure is a ``ValueError`` whose message names the argument and shows what was
wrong with it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from harness.geometry.types import FloatArray

#: Tait–Bryan orders, written in the order the rotations are applied.
EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")

#: Default tolerance for "is this matrix a rotation" checks, in float64.
ROTATION_ATOL = 1e-6

#: Below this length a vector counts as zero.
ZERO_LENGTH = 1e-300

#: Elements per block in :func:`blockwise`: small enough that a block's
#: temporaries stay in cache, large enough that the loop over blocks is cheap.
BLOCK = 8192

Kernel = Callable[..., Sequence[FloatArray]]


def as_floats(value: ArrayLike, name: str, *, trailing: tuple[int, ...] = ()) -> FloatArray:
    """Return ``value`` as a finite float64 array whose shape ends in ``trailing``."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected numbers, got {value!r} ({exc})") from None
    if trailing and (array.ndim < len(trailing) or array.shape[-len(trailing) :] != trailing):
        expected = ", ".join(str(n) for n in trailing)
        raise ValueError(f"{name}: expected shape (..., {expected}), got {array.shape}")
    if not np.isfinite(array).all():
        bad = float(array[~np.isfinite(array)].ravel()[0])  # "nan", not "np.float64(nan)"
        raise ValueError(f"{name}: components must be finite, found {bad!r} in shape {array.shape}")
    return array


def unit_vectors(value: ArrayLike, name: str) -> FloatArray:
    """Return ``value`` (shape ``(..., 3)``) scaled to unit length; zero length raises."""
    vectors = as_floats(value, name, trailing=(3,))
    largest = np.max(np.abs(vectors), axis=-1, keepdims=True)
    if np.any(largest <= ZERO_LENGTH):
        raise ValueError(f"{name}: axis must have non-zero length, got {vectors.tolist()!r}")
    return scaled_to_unit(vectors, largest)


def scaled_to_unit(vectors: FloatArray, largest: FloatArray) -> FloatArray:
    """``vectors / |vectors|``, dividing by the largest component first so that tiny
    vectors (whose squares would underflow) come out exactly as unit as large ones.
    A zero vector stays zero."""
    scaled = vectors / largest
    length = np.linalg.norm(scaled, axis=-1, keepdims=True)
    return np.asarray(scaled / np.where(length > 0, length, 1.0))  # zero stays zero


def radians(angle: ArrayLike, name: str, *, degrees: bool) -> FloatArray:
    """Return ``angle`` in radians as a finite float64 array."""
    values = as_floats(angle, name)
    return np.deg2rad(values) if degrees else values


def euler_axes(order: str, name: str = "order") -> tuple[int, int, int]:
    """Return the axis indices (0 = x, 1 = y, 2 = z) of a Tait–Bryan ``order``.

    The first letter is the rotation applied first.  Lower case is accepted.
    """
    if not isinstance(order, str) or order.upper() not in EULER_ORDERS:
        raise ValueError(f"{name}: expected one of {', '.join(EULER_ORDERS)}, got {order!r}")
    first, second, third = ("XYZ".index(letter) for letter in order.upper())
    return first, second, third


def rotation_matrices(value: ArrayLike, name: str, *, atol: float = ROTATION_ATOL) -> FloatArray:
    """Return the 3×3 rotation part of ``value`` (shape ``(..., 3, 3)`` or ``(..., 4, 4)``).

    Raises unless every matrix is orthonormal with determinant +1 within
    ``atol``: reflections, scaled and sheared matrices are refused.
    """
    matrix = as_floats(value, name)
    if matrix.ndim < 2 or matrix.shape[-2:] not in ((3, 3), (4, 4)):
        raise ValueError(f"{name}: expected shape (..., 3, 3) or (..., 4, 4), got {matrix.shape}")
    rotation = matrix[..., :3, :3]
    leading = rotation.shape[:-2]
    if leading:
        entries = rotation.reshape(*leading, 9)
        checks = blockwise(_orthogonality_and_determinant, leading, 2, entries)
        orthogonality, determinant = checks[..., 0], checks[..., 1]
    else:  # one matrix: the same kernel on its nine entries as floats, the same bits
        # without numpy's overhead on one-element arrays, which is most of the cost
        worst, det = _orthogonality_and_determinant(rotation.ravel().tolist())
        if worst <= atol and abs(det - 1.0) <= atol:
            return rotation
        orthogonality, determinant = np.asarray(worst, float), np.asarray(det, float)
    bad = (orthogonality > atol) | (np.abs(determinant - 1.0) > atol)
    if np.any(bad):
        index = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
        where = f" at index {tuple(int(i) for i in index)}" if index else ""
        kind = "a reflection" if determinant[index] < 0 else "not orthonormal"
        raise ValueError(
            f"{name}: not a rotation matrix{where}: {kind} "
            f"(|RᵀR − I| = {orthogonality[index]:.3g}, det = {determinant[index]:.6g}, "
            f"atol = {atol:g})"
        )
    return rotation


def _orthogonality_and_determinant(entries: Any) -> list[Any]:
    """max |RᵀR − I| and det R, from the nine entries of R in row-major order."""
    a, b, c, d, e, f, g, h, i = entries
    off = [
        np.abs(a * b + d * e + g * h),
        np.abs(a * c + d * f + g * i),
        np.abs(b * c + e * f + h * i),
    ]
    diagonal = [
        np.abs(a * a + d * d + g * g - 1.0),
        np.abs(b * b + e * e + h * h - 1.0),
        np.abs(c * c + f * f + i * i - 1.0),
    ]
    worst = np.maximum.reduce([*off, *diagonal])
    determinant = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return [worst, determinant]


def blockwise(
    kernel: Kernel, leading: tuple[int, ...], width: int, *inputs: FloatArray
) -> FloatArray:
    """Evaluate an element-wise ``kernel`` over ``leading`` shape, one cache-sized block at a time.

    Each input has shape ``(*leading, k)`` (or broadcasts to it).  For every
    block of elements the kernel receives each input as its ``k`` component
    rows, shape ``(k, block)``, and returns ``width`` result rows.  This is
    numpy on whole blocks, not a Python loop over elements: it only keeps
    the temporaries small.

    The result has shape ``(*leading, width)``.  It is stored component by
    component (each of the ``width`` components contiguous) and returned as
    a view in the requested shape: writing the components that way is what
    makes the kernels fast, and it is an ordinary numpy array to the caller.

    One element (a single quaternion, as every frame of a scene poses) is
    handed to the kernel as numpy scalars rather than one-element rows: the
    same IEEE operations in the same order, so the same bits, without most
    of numpy's per-call overhead on tiny arrays.
    """
    count = int(np.prod(leading, dtype=np.int64))
    flat = [_flatten(a, leading, count) for a in inputs]
    if count == 1:
        results = kernel(*(list(f[0]) for f in flat))
        return np.array(results, dtype=np.float64).reshape(*leading, width)
    components = np.empty((width, count))
    for start in range(0, count, BLOCK):
        stop = min(start + BLOCK, count)
        results = kernel(*(f[start:stop].T for f in flat))
        for row, result in zip(components, results, strict=True):
            row[start:stop] = result
    return np.moveaxis(components, 0, -1).reshape(*leading, width)


def _flatten(array: FloatArray, leading: tuple[int, ...], count: int) -> FloatArray:
    """``array`` as ``(count, k)``, broadcast over ``leading`` if it is not already that shape."""
    if array.shape[:-1] != leading:
        array = np.broadcast_to(array, (*leading, array.shape[-1]))
    return array.reshape(count, array.shape[-1])


def broadcast_shape(name: str, *arrays: Any) -> tuple[int, ...]:
    """Return the common leading shape of ``arrays`` or raise naming ``name``."""
    try:
        return np.broadcast_shapes(*(np.shape(a) for a in arrays))
    except ValueError:
        shapes = ", ".join(str(np.shape(a)) for a in arrays)
        raise ValueError(f"{name}: shapes do not broadcast: {shapes}") from None

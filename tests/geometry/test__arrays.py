"""harness.geometry._arrays: the input checks both rotation paths share, and the block evaluator."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import ArrayLike

from harness.geometry import _arrays
from harness.geometry._arrays import (
    as_floats,
    blockwise,
    broadcast_shape,
    euler_axes,
    radians,
    rotation_matrices,
    scaled_to_unit,
    unit_vectors,
)
from harness.geometry.types import FloatArray


def test_as_floats_returns_float64_of_the_shape_asked_for() -> None:
    array = as_floats([[1, 2, 3]], "v", trailing=(3,))
    assert array.dtype == np.float64
    assert array.shape == (1, 3)


@pytest.mark.parametrize(
    ("value", "trailing", "message"),
    [
        ("abc", (), r"^v: expected numbers, got 'abc'"),
        ([1.0, 2.0], (3,), r"^v: expected shape \(\.\.\., 3\), got \(2,\)$"),
        (5.0, (3,), r"^v: expected shape \(\.\.\., 3\), got \(\)$"),
        ([1.0, np.inf, 0.0], (3,), r"^v: components must be finite, found inf in shape \(3,\)$"),
        ([[0.0, np.nan]], (), r"^v: components must be finite, found nan in shape \(1, 2\)$"),
    ],
)
def test_as_floats_names_the_argument_and_what_was_wrong(
    value: ArrayLike, trailing: tuple[int, ...], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        as_floats(value, "v", trailing=trailing)


def test_unit_vectors_are_exactly_unit_even_when_tiny_or_huge() -> None:
    vectors = np.array([[3.0, 4.0, 0.0], [1e-200, 1e-200, 0.0], [1e300, 0.0, 1e300]])
    units = unit_vectors(vectors, "axis")
    np.testing.assert_allclose(np.linalg.norm(units, axis=-1), 1.0, rtol=1e-15)
    np.testing.assert_allclose(units[0], [0.6, 0.8, 0.0])
    np.testing.assert_allclose(units[1], [np.sqrt(0.5), np.sqrt(0.5), 0.0])


def test_a_zero_vector_is_refused_and_scaling_keeps_zero_zero() -> None:
    with pytest.raises(ValueError, match=r"axis: axis must have non-zero length, got \[0.0, 0.0"):
        unit_vectors([0.0, 0.0, 0.0], "axis")
    zero = np.zeros((1, 3))
    np.testing.assert_array_equal(scaled_to_unit(zero, np.ones((1, 1))), zero)


def test_radians_converts_only_when_asked() -> None:
    assert float(radians(180.0, "angle", degrees=True)) == pytest.approx(np.pi)
    assert float(radians(1.5, "angle", degrees=False)) == 1.5
    with pytest.raises(ValueError, match=r"^angle: components must be finite"):
        radians(np.nan, "angle", degrees=True)


def test_euler_axes_reads_the_order_in_application_order() -> None:
    assert euler_axes("ZXY") == (2, 0, 1)
    assert euler_axes("xyz") == (0, 1, 2)
    assert sorted(euler_axes(order) for order in _arrays.EULER_ORDERS) == sorted(
        [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]
    )
    with pytest.raises(ValueError, match=r"^order: expected one of XYZ, XZY, .*, got 'XYX'$"):
        euler_axes("XYX")


def test_rotation_matrices_take_the_3x3_part_of_a_4x4() -> None:
    transform = np.eye(4)
    transform[:3, 3] = (1.0, 2.0, 3.0)
    np.testing.assert_array_equal(rotation_matrices(transform, "m"), np.eye(3))


@pytest.mark.parametrize(
    ("matrix", "message"),
    [
        (np.diag([1.0, 1.0, -1.0]), r"^m: not a rotation matrix: a reflection .*det = -1"),
        (2 * np.eye(3), r"^m: not a rotation matrix: not orthonormal"),
        (np.eye(2), r"^m: expected shape \(\.\.\., 3, 3\) or \(\.\.\., 4, 4\), got \(2, 2\)$"),
        (
            np.stack([np.eye(3), np.eye(3), np.diag([1.0, -1.0, 1.0])]),
            r"^m: not a rotation matrix at index \(2,\): a reflection",
        ),
    ],
)
def test_rotation_matrices_refuse_what_is_not_a_rotation(matrix: FloatArray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        rotation_matrices(matrix, "m")


def test_rotation_matrices_accept_rounding_within_atol() -> None:
    nearly = np.eye(3) + 1e-9
    np.testing.assert_array_equal(rotation_matrices(nearly, "m"), nearly)
    with pytest.raises(ValueError, match="not orthonormal"):
        rotation_matrices(nearly, "m", atol=1e-12)


def test_blockwise_is_the_kernel_over_every_element_in_any_number_of_blocks(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(5, 7, 2)), rng.normal(size=(7, 3))

    def kernel(x: FloatArray, y: FloatArray) -> list[FloatArray]:
        return [x[0] * y[0] + x[1], y[2] - x[1], x[0]]

    expected = np.stack(
        [a[..., 0] * b[..., 0] + a[..., 1], b[..., 2] - a[..., 1], a[..., 0]], axis=-1
    )
    for block in (4, 8192):  # many blocks, with a partial last one; and a single block
        monkeypatch.setattr(_arrays, "BLOCK", block)
        result = blockwise(kernel, (5, 7), 3, a, b)
        assert result.shape == (5, 7, 3)
        np.testing.assert_array_equal(result, expected)


def test_broadcast_shape_names_the_inputs_that_do_not_fit() -> None:
    assert broadcast_shape("pair", np.ones((4, 1)), np.ones(3)) == (4, 3)
    with pytest.raises(ValueError, match=r"^pair: shapes do not broadcast: \(2,\), \(3,\)$"):
        broadcast_shape("pair", np.ones(2), np.ones(3))

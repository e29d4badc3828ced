"""Frame inputs as plain JSON values, converted in one place.

A scene's inputs may be built with numpy (``np.float32`` angles, ``np.int64``
counts, arrays for axes) or tuples.  :func:`plain_json` turns them into the
``dict``/``list``/``str``/``int``/``float``/``bool``/``None`` values that
JSON writes and reads back unchanged, so an input compares equal to what an
earlier update recorded for it in the manifest.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from harness.errors import SceneError


def plain_json(value: object, where: str) -> Any:
    """``value`` as plain JSON types; anything that has no JSON form raises naming ``where``."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        number = float(value)
        if not math.isfinite(number):
            raise SceneError(f"{where}: {number} has no JSON form")
        return number
    if isinstance(value, np.ndarray):
        return plain_json(value.tolist(), where)
    if isinstance(value, dict):
        if not all(isinstance(key, str) for key in value):
            raise SceneError(f"{where}: keys must be strings")
        return {key: plain_json(item, f"{where}.{key}") for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [plain_json(item, f"{where}[{i}]") for i, item in enumerate(value)]
    raise SceneError(f"{where}: a {type(value).__name__} has no JSON form")

"""Reading evidence images and writing the pictures a report adds, with OpenImageIO.

Kept apart from :mod:`harness.images` on purpose: a report reads what any
``check`` left behind, and answers ``None`` for a file it cannot read rather
than stopping the whole report.
"""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray


def read_rgb(path: Path) -> NDArray[np.uint8] | None:
    """``(H, W, 3) uint8``, or ``None`` if the file is absent, unreadable or not RGB."""
    pixels = _read(path, oiio.UINT8)
    return None if pixels is None or pixels.shape[-1] != 3 else pixels.astype(np.uint8)


def read_depth(path: Path) -> NDArray[np.float32] | None:
    """``(H, W) float32``, or ``None`` if the file is absent, unreadable or not one channel."""
    pixels = _read(path, oiio.FLOAT)
    return None if pixels is None or pixels.shape[-1] != 1 else pixels[..., 0].astype(np.float32)


def write_rgb(path: Path, pixels: NDArray[np.uint8]) -> None:
    """Write ``(H, W, 3) uint8`` as PNG, making the folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    height, width, channels = pixels.shape
    output = oiio.ImageOutput.create(str(path))
    if output is None:
        raise OSError(f"{path}: cannot write PNG: {oiio.geterror()}")
    try:
        spec = oiio.ImageSpec(width, height, channels, oiio.UINT8)
        if not output.open(str(path), spec) or not output.write_image(np.ascontiguousarray(pixels)):
            raise OSError(f"{path}: write failed: {output.geterror()}")
    finally:
        output.close()


def data_uri(path: Path) -> str:
    """The file as a ``data:`` URI (PNG, or any other bytes as octet-stream)."""
    kind = "image/png" if path.suffix.lower() == ".png" else "application/octet-stream"
    return f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def _read(path: Path, pixel_type: oiio.BASETYPE) -> NDArray[np.generic] | None:
    if not path.is_file():
        return None
    image = oiio.ImageInput.open(str(path))
    if image is None:
        oiio.geterror()
        return None
    try:
        pixels = image.read_image(pixel_type)
    finally:
        image.close()
    if pixels is None:
        return None
    array: NDArray[np.generic] = np.asarray(pixels)
    return array[..., None] if array.ndim == 2 else array

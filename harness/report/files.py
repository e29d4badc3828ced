"""Reading evidence images and writing the pictures a report adds, with OpenImageIO.

Kept apart from :mod:`harness.images` on purpose: a report reads what any
``check`` left behind, and answers ``None`` for a file it cannot read rather
than stopping the whole report.
"""

from __future__ import annotations

import base64
import struct
import zlib
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_rgb(path: Path) -> NDArray[np.uint8] | None:
    """``(H, W, 3) uint8``, or ``None`` if the file is absent, unreadable or not RGB."""
    pixels = _read(path, oiio.UINT8)
    return None if pixels is None or pixels.shape[-1] != 3 else pixels.astype(np.uint8)


def read_depth(path: Path) -> NDArray[np.float32] | None:
    """``(H, W) float32``, or ``None`` if the file is absent, unreadable or not one channel."""
    pixels = _read(path, oiio.FLOAT)
    return None if pixels is None or pixels.shape[-1] != 1 else pixels[..., 0].astype(np.float32)


def png_size(path: Path) -> tuple[int, int] | None:
    """``(width, height)`` from a PNG's header, without decoding it; ``None`` if not a PNG."""
    try:
        with path.open("rb") as file:
            head = file.read(24)
    except OSError:
        return None
    if len(head) < 24 or head[:8] != PNG_SIGNATURE or head[12:16] != b"IHDR":
        return None
    width, height = struct.unpack(">II", head[16:24])
    return (width, height) if width and height else None


def png_bytes(pixels: NDArray[np.uint8]) -> bytes:
    """``(H, W, 3) uint8`` as a PNG file: 8-bit RGB, no filter, zlib level 1.

    The report's own pictures are written this way because it is several
    times faster than a general encoder at default settings (the pictures
    are mostly flat), and a report of many failures writes one per frame.
    """
    height, width, channels = pixels.shape
    if channels != 3:
        raise ValueError(f"expected (H, W, 3) RGB, got {pixels.shape}")
    rows = np.zeros((height, 1 + width * 3), dtype=np.uint8)  # filter byte 0: none
    rows[:, 1:] = pixels.reshape(height, width * 3)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"".join(
        (
            PNG_SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", zlib.compress(rows.tobytes(), 1)),
            _chunk(b"IEND", b""),
        )
    )


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def write_rgb(path: Path, pixels: NDArray[np.uint8]) -> None:
    """Write ``(H, W, 3) uint8`` as PNG (:func:`png_bytes`), making the folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png_bytes(pixels))


def data_uri(path: Path) -> str:
    """The file as a ``data:`` URI (PNG, or any other bytes as octet-stream)."""
    kind = "image/png" if path.suffix.lower() == ".png" else "application/octet-stream"
    return png_uri(path.read_bytes(), kind)


def png_uri(data: bytes, kind: str = "image/png") -> str:
    return f"data:{kind};base64,{base64.b64encode(data).decode('ascii')}"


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

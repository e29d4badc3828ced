"""A small, fast PNG encoder for pictures nobody commits: evidence and the report's pictures.

8-bit RGB, no row filter, zlib level :data:`ZLIB_LEVEL`.  These files are
written on every run and emptied with the output folder, so speed matters
and their exact bytes do not: this encoder takes about a quarter of the time
OpenImageIO takes at any level (0.55 ms against 2 ms for a 256² frame; the
pictures are mostly flat, and compress about as small).  Goldens are not
written here: they go through :mod:`harness.image_files`, whose fixed
settings keep their bytes reproducible.  Any PNG reader decodes these files.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Fastest deflate: the files are not kept, so size is worth less than time.
ZLIB_LEVEL = 1


def png_bytes(pixels: NDArray[np.uint8]) -> bytes:
    """``(H, W, 3) uint8`` as the bytes of a PNG file."""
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
            _chunk(b"IDAT", zlib.compress(rows.tobytes(), ZLIB_LEVEL)),
            _chunk(b"IEND", b""),
        )
    )


def write_quick_png(path: Path, pixels: NDArray[np.uint8]) -> None:
    """Write ``(H, W, 3) uint8`` as :func:`png_bytes`, making the folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png_bytes(pixels))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

"""A small, fast PNG encoder for pictures nobody commits: evidence and the report's pictures.

8-bit RGB, no row filter, deflated by ISA-L (``isal``) at
:data:`DEFLATE_LEVEL` into the zlib stream that PNG specifies.  These files
are written on every run and emptied with the output folder, so speed
matters and their exact bytes do not.  Deflating a rendered 1024² frame
takes about 0.37 ms, against 5.0 ms for the standard library's zlib at its
fastest level, and gives 8 KB against 17 KB (0.024 against 0.34 ms at
256²); the whole encoding takes about 0.7 ms at 1024².  Goldens are not written
here: they go through :mod:`harness.files.image_files`, whose fixed settings keep
their bytes reproducible.  Any PNG reader decodes these files.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
from isal import isal_zlib
from numpy.typing import NDArray

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: ISA-L's levels are 0–3; 1 deflates as fast as 0 here, and smaller.
DEFLATE_LEVEL = 1


def png_bytes(pixels: NDArray[np.uint8]) -> bytes:
    """``(H, W, 3) uint8`` as the bytes of a PNG file."""
    height, width, channels = pixels.shape
    if channels != 3:
        raise ValueError(f"expected (H, W, 3) RGB, got {pixels.shape}")
    rows = np.empty((height, 1 + width * 3), dtype=np.uint8)
    rows[:, 0] = 0  # each row's filter byte: none
    rows[:, 1:] = pixels.reshape(height, width * 3)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"".join(
        (
            PNG_SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", isal_zlib.compress(rows, DEFLATE_LEVEL)),
            _chunk(b"IEND", b""),
        )
    )


def write_quick_png(path: Path, pixels: NDArray[np.uint8]) -> None:
    """Write ``(H, W, 3) uint8`` as :func:`png_bytes`, making the folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png_bytes(pixels))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

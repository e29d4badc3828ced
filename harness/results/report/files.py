"""Reading evidence images (with OpenImageIO) and writing the pictures a report adds.

Kept apart from :mod:`harness.files.image_files` on purpose: a report reads what
any ``check`` left behind, and answers ``None`` for a file it cannot read
rather than stopping the whole report.  OpenImageIO is imported only when a
file is decoded: the report of a passing run decodes none (a PNG's size
comes from its header), so the ``check`` that builds it need not load it.
"""

from __future__ import annotations

import base64
import struct
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from harness.files.image_files import QUICK_COMPRESSION_LEVEL, write_png

if TYPE_CHECKING:
    import OpenImageIO as oiio

__all__ = ["data_uri", "png_bytes", "png_size", "png_uri", "read_depth", "read_rgb", "write_rgb"]


def read_rgb(path: Path) -> NDArray[np.uint8] | None:
    """``(H, W, 3) uint8``, or ``None`` if the file is absent, unreadable or not RGB."""
    import OpenImageIO as oiio

    pixels = _read(path, oiio.UINT8)
    return None if pixels is None or pixels.shape[-1] != 3 else pixels.astype(np.uint8)


def read_depth(path: Path) -> NDArray[np.float32] | None:
    """``(H, W) float32``, or ``None`` if the file is absent, unreadable or not one channel."""
    import OpenImageIO as oiio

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


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def write_rgb(path: Path, pixels: NDArray[np.uint8]) -> None:
    """Write ``(H, W, 3) uint8`` as a quickly compressed PNG, making the folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_png(path, pixels, compression=QUICK_COMPRESSION_LEVEL)


def png_bytes(pixels: NDArray[np.uint8]) -> bytes:
    """``(H, W, 3) uint8`` as the bytes of a PNG file."""
    with tempfile.TemporaryDirectory(prefix="harness-png-") as folder:
        path = Path(folder) / "picture.png"
        write_rgb(path, pixels)
        return path.read_bytes()


def data_uri(path: Path) -> str:
    """The file as a ``data:`` URI (PNG, or any other bytes as octet-stream)."""
    kind = "image/png" if path.suffix.lower() == ".png" else "application/octet-stream"
    return png_uri(path.read_bytes(), kind)


def png_uri(data: bytes, kind: str = "image/png") -> str:
    return f"data:{kind};base64,{base64.b64encode(data).decode('ascii')}"


def _read(path: Path, pixel_type: oiio.BASETYPE) -> NDArray[np.generic] | None:
    import OpenImageIO as oiio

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

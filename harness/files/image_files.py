"""Reading and writing image files with OpenImageIO, imported only by the functions that use it.

Colour is 8-bit RGB PNG, its pixels and nothing else; depth is a single-channel float32
OpenEXR (channel ``Z``, lossless zip).  The same pixels give the same bytes (fixed
compression, :data:`PNG_COMPRESSION_LEVEL` and :data:`EXR_COMPRESSION`; no time stamp).
Reading trusts nothing in the file: a regular file under the cap of
:mod:`harness.files.bounded_files`, not a Git LFS pointer (:func:`check_image_file`), its
header checked before a pixel is decoded.  Every failure is an
:class:`~harness.errors.ImageFileError` naming the file.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from harness.errors import ImageFileError, printable
from harness.files.bounded_files import FileRefused, read_head

if TYPE_CHECKING:
    import OpenImageIO as oiio

#: zlib level of PNG's deflate (OpenImageIO's default, stated so it cannot drift).
PNG_COMPRESSION_LEVEL = 6
#: zlib's fastest level, for the pictures a run writes and nobody commits (evidence, report).
QUICK_COMPRESSION_LEVEL = 1
#: OpenEXR's lossless zip at level 4 (OpenEXR's default, stated likewise).
EXR_COMPRESSION = "zip:4"
MAX_SIDE = 8192  # pixels; twice the largest scene size (harness.scene.scene.MAX_SIDE)
MAX_DECODED_BYTES = 512 * 2**20
Size = tuple[int, int]  # (width, height)
#: How a Git LFS pointer file begins (the spec's first line; early pointers name "hawser").
LFS_POINTERS = (
    b"version https://git-lfs.github.com/spec/v1",
    b"version https://hawser.github.com/spec/v1",
)


def write_png(
    path: Path, color: NDArray[np.uint8], *, compression: int = PNG_COMPRESSION_LEVEL
) -> None:
    """Write ``(H, W, 3) uint8`` RGB and nothing else, at zlib level ``compression``
    (pictures nobody commits use :data:`QUICK_COMPRESSION_LEVEL`)."""
    import OpenImageIO as oiio

    height, width, channels = color.shape
    spec = oiio.ImageSpec(width, height, channels, oiio.UINT8)
    spec.attribute("png:compressionLevel", compression)
    _write(path, spec, color)


def write_exr(path: Path, depth: NDArray[np.float32]) -> None:
    """Write ``(H, W) float32`` depth as a lossless single-channel EXR."""
    import OpenImageIO as oiio

    height, width = depth.shape
    spec = oiio.ImageSpec(width, height, 1, oiio.FLOAT)
    spec.channelnames = ("Z",)
    spec.attribute("compression", EXR_COMPRESSION)
    spec.attribute("DateTime", "")  # no time stamp (see the module docstring)
    _write(path, spec, depth[..., None])


def read_png(path: Path, *, size: Size | None = None) -> NDArray[np.uint8]:
    """Read an 8-bit RGB image; ``size`` is what it must be."""
    import OpenImageIO as oiio

    pixels, _ = _read(path, oiio.UINT8, channels=3, size=size)
    return np.ascontiguousarray(pixels, dtype=np.uint8)


def read_exr(path: Path, *, size: Size | None = None) -> NDArray[np.float32]:
    """Read a single-channel float depth image as ``(H, W) float32``; ``size`` as for PNG."""
    import OpenImageIO as oiio

    pixels, _ = _read(path, oiio.FLOAT, channels=1, size=size)
    return np.ascontiguousarray(pixels[..., 0], dtype=np.float32)


def _read(
    path: Path, pixel_type: oiio.BASETYPE, *, channels: int, size: Size | None
) -> tuple[NDArray[np.generic], oiio.ImageSpec]:
    import OpenImageIO as oiio

    check_image_file(path)
    with _library_stderr() as printed:  # libpng prints its errors itself: into the message
        image = oiio.ImageInput.open(str(path))
        if image is None:
            raise ImageFileError(f"{path}: cannot be read as an image: {oiio.geterror()}")
        try:
            spec = image.spec()
            _check_header(path, spec, channels, size)
            pixels = image.read_image(pixel_type)
            if pixels is None:
                detail = image.geterror() or "".join(printed)
                raise ImageFileError(f"{path}: corrupt or truncated: {detail}")
        finally:
            image.close()
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    return pixels, spec


def is_lfs_pointer(path: Path) -> bool:
    """Whether ``path`` is a regular file that holds a Git LFS pointer (no error if not)."""
    try:
        return read_head(path, max(map(len, LFS_POINTERS))).startswith(LFS_POINTERS)
    except FileRefused:
        return False


def check_image_file(path: Path) -> None:
    """Raise :class:`~harness.errors.ImageFileError` unless ``path`` is a regular file under
    the size cap that could be an image: a Git LFS pointer left where its image should be
    (a clone without ``git lfs pull``) is named as one."""
    try:
        head = read_head(path, max(map(len, LFS_POINTERS)))
    except FileRefused as exc:
        raise ImageFileError(str(exc)) from None
    if head.startswith(LFS_POINTERS):
        raise ImageFileError(
            f"{printable(path)} is a Git LFS pointer, not an image: fetch it with `git lfs pull`"
        )


@contextmanager
def _library_stderr() -> Iterator[list[str]]:
    """Keep what C libraries write to file descriptor 2 off the terminal.

    libpng prints ``libpng error: ...`` itself before OpenImageIO reports the
    same error; one error must be one line, so the text is captured (and is
    in the list after the block) while OpenImageIO's message says it.
    """
    printed: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield printed
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            printed.append(sink.read(4096).decode("utf-8", "replace"))


def _check_header(path: Path, spec: oiio.ImageSpec, channels: int, size: Size | None) -> None:
    """Refuse, from the header alone, an image that is not what is expected or too large."""
    width, height = spec.width, spec.height
    if size is not None and (width, height) != size:
        raise ImageFileError(
            f"{path}: golden is {width}x{height}, the scene renders {size[0]}x{size[1]}"
        )
    if not (0 < width <= MAX_SIDE and 0 < height <= MAX_SIDE) or spec.depth > 1:
        raise ImageFileError(
            f"{path}: declares {width}x{height} pixels; at most {MAX_SIDE}x{MAX_SIDE} are read"
        )
    if spec.nchannels != channels:
        wanted = "3 channels (RGB)" if channels == 3 else f"{channels} depth channel"
        raise ImageFileError(f"{path}: expected {wanted}, found {spec.nchannels}")
    decoded = width * height * spec.nchannels * max(spec.format.size(), 4)
    if decoded > MAX_DECODED_BYTES or spec.format.size() > 8:
        raise ImageFileError(f"{path}: {spec.format} pixels of {width}x{height} are too large")


def _write(path: Path, spec: oiio.ImageSpec, pixels: NDArray[np.generic]) -> None:
    import OpenImageIO as oiio

    output = oiio.ImageOutput.create(str(path))
    if output is None:
        raise ImageFileError(f"{path}: cannot write this format: {oiio.geterror()}")
    try:
        if not output.open(str(path), spec) or not output.write_image(np.ascontiguousarray(pixels)):
            raise ImageFileError(f"{path}: write failed: {output.geterror()}")
    finally:
        output.close()

"""Reading and writing image files with OpenImageIO.

Colour is 8-bit RGB PNG with string metadata (PNG text chunks); depth is a
single-channel float32 OpenEXR (channel ``Z``, lossless zip).  Every failure
is an :class:`~harness.errors.ImageFileError` that names the file.

Files are byte-reproducible: the same pixels and metadata give the same
bytes.  Compression is fixed (:data:`PNG_COMPRESSION_LEVEL`,
:data:`EXR_COMPRESSION`), and the EXR carries no time stamp: OpenImageIO
stamps the current time into an EXR header (``capDate``, read back as
``DateTime``) unless the spec's ``DateTime`` is set, and an empty one writes
no attribute at all.

OpenImageIO is imported by the functions that use it, so that a process
that reads and writes no image file (``harness list``, a ``check`` whose
frames all pass on the golden fast path and keep no evidence) never loads it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from harness.errors import ImageFileError

if TYPE_CHECKING:
    import OpenImageIO as oiio

METADATA_PREFIX = "harness:"
#: zlib level of PNG's deflate (OpenImageIO's default, stated so it cannot drift).
PNG_COMPRESSION_LEVEL = 6
#: OpenEXR's lossless zip at level 4 (OpenEXR's default, stated likewise).
EXR_COMPRESSION = "zip:4"


def write_png(path: Path, color: NDArray[np.uint8], metadata: dict[str, str] | None = None) -> None:
    """Write ``(H, W, 3) uint8`` RGB, with ``metadata`` as ``harness:<key>`` text chunks."""
    import OpenImageIO as oiio

    height, width, channels = color.shape
    spec = oiio.ImageSpec(width, height, channels, oiio.UINT8)
    spec.attribute("png:compressionLevel", PNG_COMPRESSION_LEVEL)
    for key, value in (metadata or {}).items():
        spec.attribute(METADATA_PREFIX + key, value)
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


def read_png(path: Path) -> tuple[NDArray[np.uint8], dict[str, str]]:
    """Read an 8-bit RGB image and its ``harness:`` metadata."""
    import OpenImageIO as oiio

    pixels, spec = _read(path, oiio.UINT8)
    if spec.nchannels != 3:
        raise ImageFileError(f"{path}: expected 3 channels (RGB), found {spec.nchannels}")
    metadata = {
        a.name[len(METADATA_PREFIX) :]: str(a.value)
        for a in spec.extra_attribs
        if a.name.startswith(METADATA_PREFIX)
    }
    return np.ascontiguousarray(pixels, dtype=np.uint8), metadata


def read_exr(path: Path) -> NDArray[np.float32]:
    """Read a single-channel float depth image as ``(H, W) float32``."""
    import OpenImageIO as oiio

    pixels, spec = _read(path, oiio.FLOAT)
    if spec.nchannels != 1:
        raise ImageFileError(f"{path}: expected 1 depth channel, found {spec.nchannels}")
    return np.ascontiguousarray(pixels[..., 0], dtype=np.float32)


def _read(
    path: Path, pixel_type: oiio.TypeDesc | oiio.BASETYPE
) -> tuple[NDArray[np.generic], oiio.ImageSpec]:
    import OpenImageIO as oiio

    if not path.is_file():
        raise ImageFileError(f"{path}: no such file")
    image = oiio.ImageInput.open(str(path))
    if image is None:
        raise ImageFileError(f"{path}: cannot be read as an image: {oiio.geterror()}")
    try:
        spec = image.spec()
        pixels = image.read_image(pixel_type)
        if pixels is None:
            raise ImageFileError(f"{path}: corrupt or truncated: {image.geterror()}")
    finally:
        image.close()
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    return pixels, spec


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

"""A renderer for tests that needs no OpenGL: :class:`FakeRenderer`.

It implements :class:`harness.render.renderer.Renderer`.  For a cube transform ``T`` it
draws the axis-aligned box that bounds the orthographic projection of the
unit cube's eight corners, placed by ``T``, onto the image plane (x to the
right, y up, ``min(width, height) / 4`` pixels per scene unit, the origin at
the centre), filled with one colour and one depth; the pivot is one white
pixel, as the real stage marks it with a small sphere:

* colour: the diagonal of T's rotation ``(R₀₀, R₁₁, R₂₂)``, mapped from
  ``[−1, 1]`` to ``0–255``, so that a turn changes it;
* depth: ``10 − t_z`` (``t`` the translation of ``T``) over the box, leaning
  on the rest of ``T`` by :data:`LEAN` so that small turns and moves show; the
  pivot's ``10 − z`` at its pixel, 0 (nothing drawn) elsewhere.

Equal transforms give identical images, and so do transforms a rounding
error apart (the representations of one frame), unless a corner falls
within that error of a pixel edge; a turn or a move worth a level of colour
or a pixel of extent gives a different image.  Every value is computed by
numpy from the transform alone, so the images are the same on every machine.
"""

from __future__ import annotations

import math

import numpy as np

from harness.geometry.types import FloatArray, Vector
from harness.render.image import RenderedImage
from harness.render.provenance import Provenance
from harness.render.renderer import BACKGROUND, CUBE, MARKER, Labels, Size

#: Where a fake renderer's pixels come from: the same on every machine.
FAKE_PROVENANCE = Provenance(
    backend="fake",
    gl_renderer="FakeRenderer (tests/fakes.py)",
    gl_version="none",
    mesa_version="",
    pyrender="",
    pyopengl="",
    numpy="",
    cpu_vendor="",
    cpu_model="",
)

#: The unit cube's corners, homogeneous, one per column.
CORNERS = np.array(
    [[x, y, z, 1.0] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
).T

CAMERA_DISTANCE = 10.0

#: Weights of the rotation's nine entries and of the translation's x and y in the
#: box's depth: as on the real stage's slanted faces, a turn of a tenth of a degree
#: or a pivot moved by 0.005 changes depth by more than the default 1e-4, so the
#: audit that ``update`` runs (:mod:`harness.judge.audit`) finds the fake's frames sensitive.
LEAN = np.array([[1.0, 0.7, 0.3], [0.2, 1.3, 0.9], [0.6, 0.4, 1.7]])
LEAN_T = np.array([0.5, 0.3])


class FakeRenderer:
    """Draws the projected bounding box of the cube; counts the images it made."""

    def __init__(self, provenance: Provenance = FAKE_PROVENANCE) -> None:
        self._provenance = provenance
        self.renders = 0

    @property
    def backend(self) -> str:
        return self._provenance.backend

    @property
    def provenance(self) -> Provenance:
        return self._provenance

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        self.renders += 1
        image, _ = _draw(transform, pivot, size)
        return image

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        """The box is the cube, the pivot's pixel the marker (what :meth:`render` draws)."""
        _, labels = _draw(transform, pivot, size)
        return labels


def _draw(transform: FloatArray, pivot: Vector, size: Size) -> tuple[RenderedImage, Labels]:
    width, height = size
    scale = min(width, height) / 4
    color = np.zeros((height, width, 3), np.uint8)
    depth = np.zeros((height, width), np.float32)
    labels = np.full((height, width), BACKGROUND, np.uint8)
    corners = np.asarray(transform) @ CORNERS
    left, right = _span(width / 2 + corners[0] * scale, width)
    top, bottom = _span(height / 2 - corners[1] * scale, height)
    diagonal = np.diagonal(np.asarray(transform)[:3, :3])
    color[top:bottom, left:right] = np.rint(127.5 + 127.5 * diagonal).astype(np.uint8)
    depth[top:bottom, left:right] = CAMERA_DISTANCE - transform[2, 3] + _lean(transform)
    labels[top:bottom, left:right] = CUBE
    column = math.floor(width / 2 + pivot[0] * scale)
    row = math.floor(height / 2 - pivot[1] * scale)
    if 0 <= column < width and 0 <= row < height:
        color[row, column] = 255
        depth[row, column] = CAMERA_DISTANCE - pivot[2]
        labels[row, column] = MARKER
    return RenderedImage(color=color, depth=depth), labels


def _lean(transform: FloatArray) -> float:
    """How far the box's depth leans on the rest of the transform (see :data:`LEAN`)."""
    matrix = np.asarray(transform)
    return float(np.sum(LEAN * matrix[:3, :3]) + LEAN_T @ matrix[:2, 3])


def _span(values: FloatArray, limit: int) -> tuple[int, int]:
    """The pixels from the lowest to the highest of ``values``, clipped to ``[0, limit)``."""
    low = int(np.clip(np.floor(values.min()), 0, limit))
    high = int(np.clip(np.ceil(values.max()), 0, limit))
    return low, high

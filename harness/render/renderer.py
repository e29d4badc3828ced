"""Headless rendering through pyrender, and frames rendered from every representation.

In: a scene and a :class:`Renderer` (what the runner needs: an image of the stage for a
cube transform, and the provenance of those pixels); out: :func:`render_frames`, each
frame's images from every representation.  :class:`PyrenderRenderer` is the real one
(OSMesa or EGL, one off-screen context per image size); :func:`shared_renderer` gives
the process's, and only the edges (the CLI, the pytest plugin, a worker) call it.
"""

from __future__ import annotations

import ctypes
import functools
import itertools
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from harness.errors import RendererUnavailable
from harness.geometry.types import FloatArray, Vector
from harness.render.backend import select_backend
from harness.render.image import RenderedImage
from harness.render.installed import require_pyopengl
from harness.render.provenance import Provenance, collect_provenance

if TYPE_CHECKING:
    from harness.scene.frames import Frame
    from harness.scene.scene import Scene

Size = tuple[int, int]  # (width, height)
Labels = NDArray[np.uint8]  # (H, W): which object each pixel shows
BACKGROUND, CUBE, MARKER = 0, 1, 2
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class Renderer(Protocol):
    """Renders the :class:`~harness.render.stage.Stage`, the cube placed by a ``4×4`` transform."""

    @property
    def backend(self) -> str:
        """The OpenGL platform, ``osmesa`` or ``egl``."""
        ...

    @property
    def provenance(self) -> Provenance:
        """Where this renderer's pixels come from."""
        ...

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        """Colour and depth of the stage at ``size`` ``(width, height)``."""
        ...

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        """Which object each pixel shows, ``(H, W) uint8``: :data:`BACKGROUND`,
        :data:`CUBE` or :data:`MARKER`.  Asked for when a frame fails, and by the
        audit ``update`` runs (:mod:`harness.judge.audit`)."""
        ...


@dataclass(frozen=True)
class RenderRequest:
    """One render: the cube's ``4×4`` transform, its pivot and the image size."""

    transform: FloatArray
    pivot: Vector
    size: Size


@runtime_checkable
class RendersAhead(Protocol):
    """A renderer that can be handed many renders at once (:mod:`harness.render.render_process`):
    it may render the next ones while the caller judges the last."""

    def render_each(self, requests: Iterable[RenderRequest]) -> Iterator[RenderedImage]:
        """The image of each request, in order; ``requests`` is drawn on lazily."""
        ...


class PyrenderRenderer:
    """The stage rendered by pyrender on ``backend``, one off-screen context per size."""

    def __init__(self, backend: str) -> None:
        require_pyopengl()
        select_backend(backend)
        self._backend = backend
        self._targets: dict[Size, _Target] = {}
        self._warmed: set[Size] = set()
        self._provenance: Provenance | None = None

    @property
    def backend(self) -> str:
        return self._backend

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        target = self._target(size)
        target.stage.place(transform, pivot)
        color, depth = target.offscreen.render(target.stage.scene)
        # pyrender hands back views flipped to top-down rows; kept as views, not copied.
        return RenderedImage(color=color[..., :3].astype(np.uint8, copy=False), depth=depth)

    def render_into(
        self,
        transform: FloatArray,
        pivot: Vector,
        size: Size,
        color: NDArray[np.uint8],
        depth: NDArray[np.float32],
    ) -> None:
        """:meth:`render`, read back straight into ``color`` (rows bottom first, as OpenGL
        holds them) and ``depth`` (top row first):
        see :func:`~harness.render.readback.reading_into`."""
        from harness.render.readback import reading_into

        target = self._target(size)
        target.stage.place(transform, pivot)
        with reading_into(target.offscreen, color, depth):
            target.offscreen.render(target.stage.scene)

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        """pyrender's segmentation render (``RenderFlags.SEG``): flat colours, no lighting."""
        import pyrender

        target = self._target(size)
        target.stage.place(transform, pivot)
        node_colors = {target.stage.cube: (255, 0, 0), target.stage.marker: (0, 255, 0)}
        color, _ = target.offscreen.render(
            target.stage.scene, flags=pyrender.RenderFlags.SEG, seg_node_map=node_colors
        )
        labels = np.full(color.shape[:2], BACKGROUND, dtype=np.uint8)
        labels[color[..., 0] > 127] = CUBE
        labels[color[..., 1] > 127] = MARKER
        return labels

    def open(self, size: Size) -> None:
        """Make the off-screen context of ``size`` now (before a scene of that size runs,
        so that :attr:`provenance` is read in a context the scene renders in)."""
        self._target(size)

    def warm(self, size: Size) -> None:
        """Render once at ``size`` (:meth:`render_into`) and drop the image: a context's
        first render compiles its shaders (about 25 ms), and this takes that ahead of
        need; once a size, later calls do nothing.  Every render sets the whole stage,
        so the ones after are as they would have been."""
        if size in self._warmed:
            return
        self._warmed.add(size)
        width, height = size
        color = np.empty((height, width, 3), np.uint8)
        depth = np.empty((height, width), np.float32)
        self.render_into(np.eye(4), (0.0, 0.0, 0.0), size, color, depth)

    @property
    def provenance(self) -> Provenance:
        """Read from a live GL context once: one that exists, else one of the default
        scene size, which the first scene then renders in (no extra context)."""
        if self._provenance is None:
            from harness.scene.scene import DEFAULT_SIZE

            target = next(iter(self._targets.values()), None) or self._target(DEFAULT_SIZE)
            target.offscreen._platform.make_current()
            self._provenance = collect_provenance(self._backend)
        return self._provenance

    def _target(self, size: Size) -> _Target:
        target = self._targets.get(size)
        if target is None:
            target = self._targets[size] = _Target.make(size, self._backend)
        return target


@dataclass(frozen=True, kw_only=True)
class _Target:
    """One off-screen context and the stage built in it (pyrender meshes belong to one context)."""

    offscreen: Any
    stage: Any

    @classmethod
    def make(cls, size: Size, backend: str) -> _Target:
        width, height = size
        try:
            import pyrender

            from harness.render.readback import read_back_directly
            from harness.render.stage import Stage

            _key_contexts_by_address()
            offscreen = pyrender.OffscreenRenderer(width, height)
            read_back_directly(offscreen)
        except Exception as exc:  # pyrender raises bare Exceptions and OpenGL errors
            raise RendererUnavailable(_explain(backend, exc)) from None
        return cls(offscreen=offscreen, stage=Stage())


@functools.cache
def shared_renderer(backend: str) -> PyrenderRenderer:
    """The process's renderer for ``backend``: made once, kept, never deleted."""
    return PyrenderRenderer(backend)


@dataclass(frozen=True, kw_only=True)
class RenderedFrame:
    """A frame's images and the ``4×4`` transforms they were rendered from, by representation."""

    frame: Frame
    images: dict[str, RenderedImage]
    transforms: dict[str, FloatArray] = field(default_factory=dict)
    error: str = ""


def render_frames(scene: Scene, renderer: Renderer) -> Iterator[RenderedFrame]:
    """Each frame rendered from every representation, or the reason it could not be.

    Anything wrong with a frame's inputs (NaN, a zero axis, a value of the
    wrong type, a number so large that numpy warns of overflow, a transform
    beyond float32, which is what OpenGL is given) is that frame's error;
    its neighbours still render.  A renderer that :class:`RendersAhead` is
    handed the scene's renders as one lazy stream, drawn on ahead of the
    frames yielded; each frame's transforms are worked out once, when first
    drawn.
    """
    for_requests, for_frames = itertools.tee(_transforms(scene, frame) for frame in scene.frames)
    requests = (
        RenderRequest(transform, frame.pivot, scene.size)
        for frame, transforms in for_requests
        if not isinstance(transforms, str)
        for transform in transforms.values()
    )
    images = render_all(renderer, requests)
    for frame, transforms in for_frames:
        if isinstance(transforms, str):
            yield RenderedFrame(frame=frame, images={}, error=transforms)
            continue
        rendered = {}
        for name in transforms:
            rendered[name] = next(images)
            if name == frame.representations[0]:  # judged by its hashes: hashed meanwhile
                rendered[name].hash_in_background()
        yield RenderedFrame(frame=frame, images=rendered, transforms=transforms)


def render_all(renderer: Renderer, requests: Iterable[RenderRequest]) -> Iterator[RenderedImage]:
    """The image of each request, in order: a renderer that :class:`RendersAhead` is handed
    them as one lazy stream, any other renders each when it is taken."""
    if isinstance(renderer, RendersAhead):
        return renderer.render_each(requests)
    return (renderer.render(r.transform, r.pivot, r.size) for r in requests)


def _transforms(scene: Scene, frame: Frame) -> tuple[Frame, dict[str, FloatArray] | str]:
    """The frame's transforms by representation, or its error."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)  # overflow is the frame's error
            transforms = frame.transforms()
        for name, transform in transforms.items():
            if not np.all(np.abs(transform) <= _FLOAT32_MAX):  # NaN fails this too
                raise ValueError(
                    f"representation {name!r} gives a transform that is not finite in float32"
                )
    except Exception as exc:  # the inputs are the script's: any failure is the frame's
        return frame, f"{scene.name}/{frame.name}: {_reason(exc)}"
    return frame, transforms


def _reason(exc: Exception) -> str:
    """A frame's error: the message of a ValueError as is, anything else with its type."""
    if isinstance(exc, ValueError | TypeError | ArithmeticError):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


def _key_contexts_by_address() -> None:
    """Make PyOpenGL's current-context handle usable as a dictionary key.

    With PyOpenGL 3.1.5+ on OSMesa, every ``GetCurrentContext()`` returns a new
    ``OSMesaContext_pointer`` object, and two of them never compare equal.
    pyrender keys its shader-program cache on that handle, so the cache
    missed on every render: each frame recompiled its shaders, which cost
    about 3 MB of llvmpipe JIT code per mesh per frame (never freed while
    the context lives) and half the render time.  Keying on the address the
    handle points at restores the cache.  The shaders, and so the pixels,
    are the same.
    """
    import OpenGL.contextdata as contextdata

    original = contextdata.getContext
    if getattr(original, "keyed_by_address", False):
        return

    def get_context(context: Any = None) -> Any:
        handle = original(context)
        return handle if isinstance(handle, int) else ctypes.cast(handle, ctypes.c_void_p).value

    get_context.keyed_by_address = True  # type: ignore[attr-defined]
    contextdata.getContext = get_context


def _explain(backend: str, exc: Exception) -> str:
    hint = {
        "osmesa": "OSMesa comes from Debian's libosmesa6 (apt-get install libosmesa6), "
        "and needs PyOpenGL 3.1.5 or later",
        "egl": "EGL comes from Debian's libegl1 and libegl-mesa0, or a GPU driver",
    }[backend]
    return f"cannot start the {backend} renderer: {type(exc).__name__}: {exc}. {hint}"

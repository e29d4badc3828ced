"""Rendering in a child process, a few renders ahead of the judging.

In: a scene's renders (:meth:`RenderProcess.render_each`); out: their images, the
child's renderer's pixels byte for byte, rendered ahead into shared memory while this
process judges.  ``check -j 1`` renders through it.  The child is *spawned*, never
forked, so a script that starts one keeps its work under ``if __name__ == "__main__"``.
What holds when the child dies, on Ctrl-C and at a timeout: ``docs/internals.md``.
"""

from __future__ import annotations

import contextlib
import errno
import multiprocessing
import multiprocessing.util
import os
import signal
import sys
import types
from collections import deque
from collections.abc import Generator, Iterable
from dataclasses import dataclass, field
from multiprocessing import resource_tracker
from multiprocessing.connection import Connection
from multiprocessing.context import SpawnProcess
from multiprocessing.shared_memory import SharedMemory
from typing import TYPE_CHECKING, Any

from harness.errors import RendererUnavailable, RenderFailed

if TYPE_CHECKING:  # numpy and the rest load after the child has started
    from harness.geometry.types import FloatArray, Vector
    from harness.render.image import RenderedImage
    from harness.render.provenance import Provenance
    from harness.render.renderer import Labels, RenderRequest, Size

RING_BYTES = 64 << 20  # shared memory for one image size's slots
MOST_SLOTS = 64
_PIXEL_BYTES = 3 + 4  # RGB uint8, then depth float32
_REAP_WITHIN = 5.0  # seconds a killed child has to be gone


def _slots_for(size: Size, room: int) -> int:
    """How many images of ``size`` a ring holds: as many as :data:`RING_BYTES` hold (at
    least 2, at most :data:`MOST_SLOTS`), but no more than half the ``room`` free for
    shared memory holds (0 where not one fits)."""
    width, height = size
    image = width * height * _PIXEL_BYTES
    return min(MOST_SLOTS, max(2, RING_BYTES // image), room // 2 // image)


def _room() -> int:
    """Bytes free for shared memory (``/dev/shm`` on Linux, small in some containers)."""
    try:
        stats = os.statvfs("/dev/shm")
    except OSError:  # not Linux: no smaller bound known
        return 2 * MOST_SLOTS * RING_BYTES
    return stats.f_bavail * stats.f_frsize


class _Ring:
    """Slots for images of one size in shared memory, made here (with ``slots``) or
    attached to by ``name``: colour rows bottom first (as OpenGL reads them), then depth."""

    def __init__(self, size: Size, slots: int = 0, name: str | None = None) -> None:
        import numpy as np

        width, height = size
        self.memory = SharedMemory(
            name, create=name is None, size=slots * width * height * _PIXEL_BYTES
        )
        if name is None:
            self._reserve()
        slots = self.memory.size // (width * height * _PIXEL_BYTES)
        pixels = slots * width * height
        self.color = np.ndarray((slots, height, width, 3), np.uint8, self.memory.buf)
        self.depth = np.ndarray((slots, height, width), np.float32, self.memory.buf, pixels * 3)
        self.free = list(range(slots))
        self.slots = slots

    def _reserve(self) -> None:
        """Allocate the slots' memory now, so that a full ``/dev/shm`` (a container's is
        small, and every worker's render process makes rings) is an :class:`OSError`
        here, not a SIGBUS when a slot is first written; other processes sizing their
        rings see it taken."""
        try:
            # SharedMemory keeps its descriptor private; typeshed does not declare it.
            os.posix_fallocate(self.memory._fd, 0, self.memory.size)  # type: ignore[attr-defined]
        except OSError as exc:
            if exc.errno not in (errno.ENOSPC, errno.ENOMEM):
                return  # a file system that cannot reserve: written as the slots fill
            self.memory.close()
            self.memory.unlink()
            raise

    def copy_out(self, slot: int) -> RenderedImage:
        """A slot's image, copied (top row first) and read-only."""
        import numpy as np

        from harness.render.image import RenderedImage

        color, depth = np.flip(self.color[slot], 0).copy(), self.depth[slot].copy()
        color.flags.writeable = depth.flags.writeable = False
        return RenderedImage(color=color, depth=depth)

    def close(self, *, unlink: bool = True) -> None:
        """Unmap the slots, and (with ``unlink``) remove them: a process that maps them
        still keeps its map."""
        del self.color, self.depth
        with contextlib.suppress(BufferError):  # a view left in a traceback: unmapped later
            self.memory.close()
        if unlink:
            self.memory.unlink()


class _Process(SpawnProcess):
    """A spawned process, polled as a :class:`subprocess.Popen` is."""

    def poll(self) -> int | None:
        return self.exitcode


@dataclass(eq=False)
class _Asked:
    """A request sent to ``child``, and its answer once it came."""

    child: _Child
    ring: _Ring | None = None  # the ring the image goes into, if any
    slot: int = -1
    answer: tuple[str, Any] | None = None


@dataclass(eq=False)
class _Child:
    """One child process, its connection, its rings, and the requests it has not answered."""

    process: _Process
    conn: Connection
    rings: dict[Size, _Ring] = field(default_factory=dict)
    refused: set[Size] = field(default_factory=set)  # sizes whose ring found no room
    waiting: deque[_Asked] = field(default_factory=deque)
    answered: int = 0  # any at all shows the child started


class RenderProcess:
    """A :class:`~harness.render.renderer.Renderer` whose renders happen in a child process.

    It :class:`~harness.render.renderer.RendersAhead`.  Start it early: the child
    imports pyrender while this process does other work.
    """

    def __init__(self, backend: str) -> None:
        self._backend = backend
        self._child: _Child | None = None
        self._provenance: Provenance | None = None
        self._unreaped: list[_Process] = []  # killed, not yet waited for
        self._started()

    @property
    def backend(self) -> str:
        return self._backend

    @property
    def provenance(self) -> Provenance:
        if self._provenance is None:
            self._provenance = self._take(self._ask(("provenance",)))
        return self._provenance

    def open(self, size: Size) -> None:
        """Make the child's context of ``size`` (see
        :meth:`~harness.render.renderer.PyrenderRenderer.open`), and learn the
        :attr:`provenance` with it."""
        self._provenance = self._take(self._ask(("open", size)))

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        image: RenderedImage = self._take(self._ask(("render", size, transform, pivot)))
        return image

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        labels: Labels = self._take(self._ask(("segment", size, transform, pivot)))
        return labels

    def render_each(
        self, requests: Iterable[RenderRequest]
    ) -> Generator[RenderedImage, None, None]:
        """The image of each request, in order, the child as far ahead as its ring allows."""
        pending: deque[_Asked] = deque()
        for request in requests:
            while True:  # the child and its ring anew after each image handed over
                child = self._started()
                ring = self._ring(child, request.size)
                if ring is None or ring.free:
                    break
                if pending:  # every slot is owed: the oldest image first
                    yield self._take(pending.popleft())
                else:  # owed to the renders a scene that stopped early left behind
                    self._receive(child)
            if ring is None:  # no room in shared memory: one at a time, through the connection
                while pending:
                    yield self._take(pending.popleft())
                yield self.render(request.transform, request.pivot, request.size)
                continue
            slot = ring.free.pop()
            message = ("into", request.size, request.transform, request.pivot)
            pending.append(self._ask((*message, ring.memory.name, slot), child, ring, slot))
        while pending:
            yield self._take(pending.popleft())

    def close(self, *, wait: bool = True) -> None:
        """End the child now (the next render starts another).  With ``wait=False`` it is
        killed but not waited for, so that its exit overlaps this process's next work; a
        later :meth:`close` reaps it."""
        child, self._child = self._child, None
        if child is not None:
            self._end(child, wait=wait)
        if wait:
            while self._unreaped:
                _kill(self._unreaped.pop())

    def _ring(self, child: _Child, size: Size) -> _Ring | None:
        """The child's ring for ``size``, made now if it has none (the rings of other
        sizes that owe nothing give their room back first); None where none fits."""
        ring = child.rings.get(size)
        if ring is None and size not in child.refused:
            for other in [k for k, r in child.rings.items() if len(r.free) == r.slots]:
                child.rings.pop(other).close()
            slots = _slots_for(size, _room())
            if slots:
                try:
                    ring = child.rings[size] = _Ring(size, slots)
                except OSError:  # taken meanwhile by another process: through the connection,
                    child.refused.add(size)  # not tried again for each render of this child
        return ring

    def _ask(
        self,
        message: tuple[Any, ...],
        child: _Child | None = None,
        ring: _Ring | None = None,
        slot: int = -1,
    ) -> _Asked:
        """Send ``message`` to ``child`` (by default the one alive, or a new one)."""
        child = child or self._started()
        asked = _Asked(child, ring, slot)
        child.waiting.append(asked)  # before its answer can come
        try:
            child.conn.send(message)
        except OSError:  # the child is gone: told by the answer never coming
            pass
        except BaseException:  # a timeout or Ctrl-C mid-send: sent or not, no one can tell
            self._end(child)
            raise
        return asked

    def _take(self, asked: _Asked) -> Any:
        """The answer to ``asked``, waiting for it; a failure raises."""
        while asked.answer is None:
            if asked.child is not self._child:
                raise RenderFailed(f"the {self._backend} render process was stopped")
            self._receive(asked.child)
        kind, value = asked.answer
        if kind == "unavailable":
            raise RendererUnavailable(value)
        if kind == "error":
            raise RenderFailed(f"the {self._backend} render process: {value}")
        return value

    def _receive(self, child: _Child) -> None:
        """Take the child's next answer, copying its image out of the ring."""
        try:
            kind, value = child.conn.recv()
            asked = child.waiting.popleft()
            child.answered += 1
            if asked.ring is not None:
                if kind == "ok":
                    value = asked.ring.copy_out(asked.slot)
                asked.ring.free.append(asked.slot)
            asked.answer = (kind, value)
        except (EOFError, OSError):  # the child died
            self._end(child)
            raise self._death(child) from None
        except BaseException:  # a timeout or Ctrl-C: the child cannot be trusted
            self._end(child)
            raise

    def _death(self, child: _Child) -> RendererUnavailable | RenderFailed:
        status = child.process.exitcode
        how = f"exited with status {status}"
        if status is not None and status < 0:
            how = f"was killed by {signal.Signals(-status).name}"
        if not child.answered:
            return RendererUnavailable(
                f"the {self._backend} render process {how} before it rendered anything"
            )
        return RenderFailed(f"the {self._backend} render process {how}")

    def _started(self) -> _Child:
        """The child, started anew if there is none, or it died owing nothing."""
        child = self._child
        if child is not None and not child.waiting and not child.process.is_alive():
            self._end(child)
            child = None
        if child is None:
            child = self._child = _spawn(self._backend)
        return child

    def _end(self, child: _Child, *, wait: bool = True) -> None:
        """Kill the child (it holds nothing worth an orderly end); what it owed is lost."""
        if self._child is child:
            self._child = None
        _kill(child.process, wait=wait)
        if not wait:  # reaped by a later close, or here, once gone, by a later _end
            self._unreaped = [p for p in self._unreaped if p.poll() is None and _exists(p)]
            self._unreaped.append(child.process)
        child.conn.close()
        for ring in child.rings.values():
            ring.close()
        child.rings.clear()


def _spawn(backend: str) -> _Child:
    ours, theirs = multiprocessing.get_context("spawn").Pipe()
    process = _Process(target=_serve, args=(theirs, backend), daemon=True)
    # Ctrl-C is held until the child ignores it, in a process group of its own (the
    # resource tracker is started first: starting it lets Ctrl-C through again).
    resource_tracker.ensure_running()
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        process.start()
    except OSError as exc:
        ours.close()
        raise RendererUnavailable(f"cannot start the {backend} render process: {exc}") from None
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        theirs.close()
    return _Child(process=process, conn=ours)


def _exists(process: _Process) -> bool:
    """Whether ``process`` is still there to reap (a child reaped by another waiter, which
    :meth:`~multiprocessing.Process.poll` cannot tell from a live one, is not)."""
    try:
        os.kill(process.pid or 0, 0)
    except ProcessLookupError:
        return False
    return True


def _kill(process: _Process, *, wait: bool = True) -> None:
    """Kill and (with ``wait``) reap; a child stuck in the kernel (a GPU driver) is left
    to its reaper."""
    process.kill()
    if wait:
        process.join(_REAP_WITHIN)


_PROCESSES: dict[str, RenderProcess] = {}


def render_process(backend: str) -> RenderProcess:
    """This process's render process for ``backend``: started on the first call, kept,
    and its child started again now if it was let go (a ``check`` run again in this
    process starts its child as early as the first did)."""
    process = _PROCESSES.get(backend)
    if process is None:
        process = _PROCESSES[backend] = RenderProcess(backend)
        # Closed as the process exits, a -j N worker too (multiprocessing's children skip
        # atexit): its child killed and its shared memory removed.
        multiprocessing.util.Finalize(None, process.close, exitpriority=10)
    process._started()
    return process


def end_render_processes() -> None:
    """End this process's render processes and wait for them, so that their time is
    counted as this process's by whatever waits for it (``time``, a benchmark)."""
    for process in _PROCESSES.values():
        process.close()


# The child.


def _serve(conn: Connection, backend: str) -> None:
    """Answer requests in order until the connection closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C held since the start is dropped
    os.setpgid(0, 0)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)  # stdout is the command's
    _without_what_rendering_never_uses()
    from harness.render.renderer import shared_renderer

    with contextlib.suppress(Exception):  # imported now; a failure is told when asked
        shared_renderer(backend)
        import pyrender  # noqa: F401

        import harness.render.stage  # noqa: F401
    rings: dict[str, _Ring] = {}
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return  # this process's parent is gone
        answer: tuple[str, Any]
        try:
            answer = ("ok", _answer(message, rings, backend))
        except RendererUnavailable as exc:
            answer = ("unavailable", str(exc))
        except Exception as exc:  # the parent reports it, naming the process
            answer = ("error", f"{type(exc).__name__}: {exc}")
        try:
            conn.send(answer)
        except OSError:
            return
        if message[0] == "open":  # a context's first render compiles its shaders: now,
            with contextlib.suppress(Exception):  # while the parent gets on
                shared_renderer(backend).warm(message[1])


#: What pyrender and trimesh import that the child never uses: scipy, trimesh's soft
#: dependency (the stage's box and sphere need none of it).
UNUSED_HERE = ("scipy",)


def _without_what_rendering_never_uses() -> None:
    """Let ``import pyrender`` skip what the child never uses: :data:`UNUSED_HERE`
    (unless loaded already) is marked absent, as if not installed, and a stand-in
    takes the place of pyrender's on-screen viewer (pyglet)."""
    for name in UNUSED_HERE:
        sys.modules.setdefault(name, None)  # type: ignore[arg-type]  # None: absent

    class Viewer:
        def __init__(self, *args: object, **kwargs: object) -> None:
            raise RuntimeError("pyrender's viewer is not loaded in the render process")

    stand_in = types.ModuleType("pyrender.viewer", "pyrender's viewer: not loaded here")
    stand_in.Viewer = Viewer  # type: ignore[attr-defined]
    sys.modules.setdefault("pyrender.viewer", stand_in)


def _answer(message: tuple[Any, ...], rings: dict[str, _Ring], backend: str) -> Any:
    from harness.render.renderer import shared_renderer

    kind, *rest = message
    renderer = shared_renderer(backend)
    if kind == "provenance":
        return renderer.provenance
    if kind == "open":
        renderer.open(rest[0])
        return renderer.provenance
    size, transform, pivot, *into = rest
    if kind == "segment":
        return renderer.segment(transform, pivot, size)
    if kind == "render":
        return renderer.render(transform, pivot, size)
    name, slot = into
    ring = rings.get(name)
    if ring is None:  # a new ring: the parent has let the others go, or will
        for old in rings.values():
            old.close(unlink=False)
        rings.clear()
        ring = rings[name] = _Ring(size, name=name)
    renderer.render_into(transform, pivot, size, ring.color[slot], ring.depth[slot])
    return None

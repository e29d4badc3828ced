"""Rendering in a process of its own, a few renders ahead of the judging.

``check`` in one process (``-j 1``, the default) renders through
:class:`RenderProcess`: a child process, started as the command starts,
holds the OpenGL context and its :func:`~harness.render.renderer.shared_renderer`,
while this process loads the scenes and judges.  Handed a scene's renders
(:meth:`RenderProcess.render_each`), the child renders ahead while this
process judges the last one, so the judging runs on another core instead
of between renders.  The pixels are the child's renderer's, byte for byte.

The two talk over a ``SOCK_SEQPACKET`` socket pair: each request is one
pickled tuple, and the child answers requests in the order they were sent,
in a pickled list: the answers of up to :data:`ANSWERS_AT_ONCE` requests,
when more requests wait and the ring has slots to spare (each message wakes
a parent waiting for it; an answer held keeps its slot from the renders
ahead).
Pixels travel through shared memory, one ring of slots per image size
that both processes map (:func:`_slots_for`: 64 slots at 256², 8 at
1024²).  The child reads its renders back straight into a slot
(:func:`~harness.render.readback.reading_into`); a slot is copied out as soon as
its answer arrives, and only then used again, so an image never changes
under its reader.  An image whose bytes are the last one's (a frame's representations
agree) is not copied again: it shares that one's arrays, which are
read-only.  The child is as far ahead as the ring allows, less one slot, kept
for the renders a failing frame asks for one at a time
(:meth:`RenderProcess.render`, :meth:`RenderProcess.segment`).  The
slots carry this process over its own pauses (a scene's first frame, a
measured comparison), and the time the child takes to start is used by
:meth:`RenderProcess.meanwhile`.

The child is started by ``exec`` (a ``fork()``\\ ed child of a process with an
llvmpipe context hangs; this process never makes one), with ``python -P``
(this harness, not one in the current directory), in a process group of its
own: a terminal's Ctrl-C is this process's to handle, and the child ignores
SIGINT besides.  It ends itself, skipping its teardown, when the socket
closes: when this process ends, however it ends.  When the child dies (a
driver's segfault), or this process stops waiting for it (a ``--timeout``,
Ctrl-C, landing anywhere in a request or an answer), the child is killed
and the next render starts a fresh one; a render that was lost raises
:class:`~harness.errors.RenderFailed`.  A child found dead while it owed
nothing is replaced before the next request.  The ``harness`` command kills
and reaps its render processes as it ends (:func:`end_render_processes`), so
their time is counted as its own.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import mmap
import os
import pickle
import select
import signal
import socket
import subprocess
import sys
import tempfile
import types
from collections import deque
from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from harness.errors import RendererUnavailable, RenderFailed

if TYPE_CHECKING:  # numpy and the rest load after the child has started
    from numpy.typing import NDArray

    from harness.geometry.types import FloatArray, Vector
    from harness.render.image import RenderedImage
    from harness.render.provenance import Provenance
    from harness.render.renderer import Labels, RenderRequest, Size

RING_BYTES = 32 << 20  # shared memory for one image size's slots, as a rule
MOST_SLOTS = 64
#: A measured comparison stops the judging for about four renders' time at any size (both
#: scale with the pixels), and the child renders on into the ring's slots meanwhile: with
#: only 4 slots at 1024², it waited 75–89 ms in 200 renders; with 8, 5–8 ms.
FEWEST_SLOTS = 8
RING_MOST_BYTES = 128 << 20  # the most a ring may take to hold FEWEST_SLOTS
#: At most this many answers go in one message, while more requests wait: each message
#: wakes a parent waiting for it, which costs the child about 70 µs (4 % of a 256² render).
ANSWERS_AT_ONCE = 4
SLOTS_PER_ANSWER_HELD = 16  # a ring's slots for each answer that waits for others
_PIXEL_BYTES = 3 + 4  # RGB uint8, then depth float32
_LIMIT = 1 << 16  # bytes: every message is far smaller (pixels go through the rings; an
# error is cut to 2,000 characters, so that a message of them fits too)
_REAP_WITHIN = 5.0  # seconds a killed child has to be gone


def _slots_for(size: Size) -> int:
    """How many images of ``size`` a ring holds: as many as :data:`RING_BYTES` holds, up
    to :data:`MOST_SLOTS`; but at least :data:`FEWEST_SLOTS` (fewer only where they would
    take more than :data:`RING_MOST_BYTES`), and 2 in any case."""
    width, height = size
    image = width * height * _PIXEL_BYTES
    most = min(RING_BYTES // image, MOST_SLOTS)
    return max(most, min(FEWEST_SLOTS, RING_MOST_BYTES // image), 2)


class _Ring:
    """``slots`` images of one size in shared memory: colour (rows bottom first, as
    OpenGL reads them), then depth (top row first), by slot."""

    def __init__(self, size: Size, slots: int, fd: int) -> None:
        import numpy as np

        width, height = size
        colour_bytes = slots * height * width * 3
        self._map = mmap.mmap(fd, slots * height * width * _PIXEL_BYTES)
        self.color = np.ndarray((slots, height, width, 3), np.uint8, self._map)
        self.depth = np.ndarray((slots, height, width), np.float32, self._map, colour_bytes)
        self.free = list(range(slots))
        self.last: RenderedImage | None = None  # the last image copied out

    @classmethod
    def create(cls, size: Size) -> tuple[_Ring, int]:
        """A new ring and the file descriptor that maps it (for the child; close it after)."""
        width, height = size
        slots = _slots_for(size)
        if hasattr(os, "memfd_create"):
            fd = os.memfd_create("harness-ring", os.MFD_CLOEXEC)
        else:  # no memfd (not Linux): an unlinked temporary file serves
            fd, path = tempfile.mkstemp(prefix="harness-ring-")
            os.unlink(path)
        os.ftruncate(fd, slots * height * width * _PIXEL_BYTES)
        return cls(size, slots, fd), fd

    @property
    def slots(self) -> int:
        return int(self.depth.shape[0])

    def labels(self, slot: int) -> Labels:
        """A slot's colour bytes, seen as one ``(H, W)`` label image."""
        height, width = self.depth.shape[1:]
        labels: Labels = self.color[slot].reshape(-1)[: height * width].reshape(height, width)
        return labels


@dataclass
class _Child:
    """One child process, its end of the socket, and the requests it has not answered."""

    process: subprocess.Popen[bytes]
    sock: socket.socket
    first: int  # the number of the first request it was sent
    rings: dict[Size, _Ring] = field(default_factory=dict)
    waiting: deque[tuple[int, str, _Ring | None, int]] = field(default_factory=deque)
    answered: int = 0  # requests answered so far: any at all shows the child started


class RenderProcess:
    """A :class:`~harness.render.renderer.Renderer` whose renders happen in a child process.

    It :class:`~harness.render.renderer.RendersAhead`.  Start it early: the child
    imports pyrender and makes its context while this process does other work.
    """

    def __init__(self, backend: str) -> None:
        self._backend = backend
        self._child: _Child | None = None
        self._sent = 0  # requests numbered in the order sent, across children
        self._answers: dict[int, Any] = {}  # answered, not yet taken
        self._forgotten: set[int] = set()  # sent, no longer wanted
        self._provenance: Provenance | None = None
        self._asked: int | None = None  # the request for provenance, if it is on its way
        self._meanwhile: list[Callable[[], object]] = []
        self._unreaped: list[subprocess.Popen[bytes]] = []  # killed, not yet waited for
        self._started()

    @property
    def backend(self) -> str:
        return self._backend

    @property
    def provenance(self) -> Provenance:
        if self._provenance is None:
            asked, self._asked = self._asking(self._started()), None
            self._provenance = self._take(asked)
        return self._provenance

    def open(self, size: Size) -> None:
        """Make the child's context of ``size`` (see :meth:`PyrenderRenderer.open`), and
        ask for :attr:`provenance` with it: the child reads it, then renders once to
        compile the context's shaders, while this process gets on."""
        child = self._started()
        opened = self._send(child, ("open", size))
        if self._provenance is None:
            self._asking(child)
        self._take(opened)

    def render(self, transform: FloatArray, pivot: Vector, size: Size) -> RenderedImage:
        image: RenderedImage = self._take(self._one("render", transform, pivot, size))
        return image

    def segment(self, transform: FloatArray, pivot: Vector, size: Size) -> Labels:
        labels: Labels = self._take(self._one("segment", transform, pivot, size))
        return labels

    def meanwhile(self, work: Callable[[], object]) -> None:
        """Do ``work`` the first time this process would otherwise wait for the child
        (while it starts, say): work that would later hold the renders up.  It is done
        ahead of need, so a failure is left to show where the work is needed."""
        self._meanwhile.append(work)

    def render_each(
        self, requests: Iterable[RenderRequest]
    ) -> Generator[RenderedImage, None, None]:
        """The image of each request, in order, the child as far ahead as its ring allows."""
        pending: deque[int] = deque()
        upcoming = iter(requests)
        held: RenderRequest | None = None
        try:
            while True:
                while True:
                    if held is None:
                        held = next(upcoming, None)
                    if held is None:
                        break
                    child = self._started()
                    ring = self._ring(child, held.size)
                    if pending and len(ring.free) <= 1:  # the last slot: for one-at-a-time
                        break
                    pending.append(self._request_of(child, ring, "render", held))
                    held = None
                if not pending:
                    return
                yield self._take(pending.popleft())
        finally:  # abandoned early: the answers still coming are dropped
            for number in pending:
                self._forget(number)

    def close(self, *, wait: bool = True) -> None:
        """End the child now, even while it starts (the next render starts another).
        With ``wait=False`` the child is killed but not waited for, so its exit (freeing
        its memory) overlaps this process's next work; a later :meth:`close` reaps it."""
        child, self._child = self._child, None
        if child is not None:
            self._end(child, wait=wait)
        if wait:
            while self._unreaped:
                _kill(self._unreaped.pop())

    # Requests and answers.

    def _one(self, kind: str, transform: FloatArray, pivot: Vector, size: Size) -> int:
        """Ask for one render (or segmentation) now, outside a stream."""
        from harness.render.renderer import RenderRequest

        child = self._started()  # once: every message of one request goes to one child
        request = RenderRequest(transform, pivot, size)
        return self._request_of(child, self._ring(child, size), kind, request)

    def _asking(self, child: _Child) -> int:
        """The request for :attr:`provenance` on its way, or else one sent to ``child``."""
        if self._asked is None or not self._owed(self._asked):
            self._asked = self._send(child, ("provenance",))
        return self._asked

    def _request_of(self, child: _Child, ring: _Ring, kind: str, request: RenderRequest) -> int:
        """Send ``request`` to ``child``, into a slot of its ``ring`` for the size."""
        while not ring.free:
            self._receive()
        slot = ring.free.pop()
        message = (kind, request.size, slot, request.transform, request.pivot)
        return self._send(child, message, "image" if kind == "render" else "labels", ring, slot)

    def _ring(self, child: _Child, size: Size) -> _Ring:
        ring = child.rings.get(size)
        if ring is None:
            ring, fd = _Ring.create(size)
            try:
                self._take(self._send(child, ("ring", size, ring.slots), fds=(fd,)))
            finally:
                os.close(fd)
            child.rings[size] = ring
        return ring

    def _send(
        self,
        child: _Child,
        message: tuple[Any, ...],
        answer: str = "value",
        ring: _Ring | None = None,
        slot: int = -1,
        fds: tuple[int, ...] = (),
    ) -> int:
        data = pickle.dumps(message, pickle.HIGHEST_PROTOCOL)
        number, self._sent = self._sent, self._sent + 1
        child.waiting.append((number, answer, ring, slot))  # before its answer can come
        try:
            if fds:
                socket.send_fds(child.sock, [data], list(fds))
            else:
                child.sock.send(data)
        except OSError:  # the child is gone: its death is told by the answer never coming
            pass
        except BaseException:  # a timeout or Ctrl-C mid-send: sent or not, no one can tell
            self._end(child)
            raise
        return number

    def _take(self, number: int) -> Any:
        """The answer to request ``number``, waiting for it; a failure raises."""
        try:
            while number not in self._answers:
                if not self._owed(number):  # owed by a child ended
                    raise RenderFailed(f"the {self._backend} render process was stopped")
                self._receive()
            kind, value = self._answers.pop(number)
        except BaseException:  # a timeout or Ctrl-C: its answer may have come (with a
            self._answers.pop(number, None)  # message whose reading failed), and no one
            raise  # will take it now
        if kind == "ok":
            return value
        if kind == "unavailable":
            raise RendererUnavailable(value)
        raise RenderFailed(f"the {self._backend} render process: {value}")

    def _owed(self, number: int) -> bool:
        """Request ``number``'s answer is here or will come (its child is the one alive)."""
        child = self._child
        return number in self._answers or (child is not None and number >= child.first)

    def _forget(self, number: int) -> None:
        if self._answers.pop(number, None) is None and self._owed(number):
            self._forgotten.add(number)  # still owed by the child: dropped when it comes

    def _receive(self) -> None:
        """Take the child's next message of answers, copying their pixels out of the
        ring.  Only called while the child owes one."""
        child = self._child
        assert child is not None, "no child"
        assert child.waiting, "no answer is owed"
        while self._meanwhile and not _readable(child.sock):
            with contextlib.suppress(Exception):
                self._meanwhile.pop(0)()
        try:
            data = child.sock.recv(_LIMIT)
        except OSError:  # reset by a child that died with requests unread
            data = b""
        except BaseException:  # a timeout or Ctrl-C while waiting: the child cannot be trusted
            self._end(child)
            raise
        if not data:
            self._end(child)
            raise self._death(child)
        try:
            for kind, value in pickle.loads(data):  # the answers to the oldest requests
                number, answer, ring, slot = child.waiting.popleft()
                child.answered += 1
                if kind == "ok" and ring is not None:
                    value = _copy_out(ring, slot, answer)
                if ring is not None:
                    ring.free.append(slot)
                if number in self._forgotten:
                    self._forgotten.discard(number)
                else:
                    self._answers[number] = (kind, value)
        except BaseException:  # a timeout or Ctrl-C mid-answer: the answers and their
            self._end(child)  # slots are lost, and the child with them
            raise

    def _death(self, child: _Child) -> RendererUnavailable | RenderFailed:
        status = child.process.poll()
        how = f"exited with status {status}"
        if status is not None and status < 0:
            how = f"was killed by {signal.Signals(-status).name}"
        if not child.answered:  # it never started
            return RendererUnavailable(
                f"the {self._backend} render process {how} before it rendered anything"
            )
        return RenderFailed(f"the {self._backend} render process {how}")

    def _started(self) -> _Child:
        """The child, started anew if there is none, or it died owing nothing."""
        child = self._child
        if child is not None and not child.waiting and child.process.poll() is not None:
            self._end(child)
            child = None
        if child is None:
            child = self._child = _spawn(self._backend, first=self._sent)
        return child

    def _end(self, child: _Child, *, wait: bool = True) -> None:
        """Kill the child (it holds nothing worth an orderly end); what it owed is lost."""
        if self._child is child:
            self._child = None
        _kill(child.process, wait=wait)
        if not wait:  # reaped by a later close, or here, once gone, by a later _end
            self._unreaped = [p for p in self._unreaped if p.poll() is None]
            self._unreaped.append(child.process)
        child.sock.close()
        for number, *_ in child.waiting:
            self._forgotten.discard(number)


def _copy_out(ring: _Ring, slot: int, answer: str) -> RenderedImage | Labels:
    """A slot's pixels, copied; or, when they are the last image's (the representations of
    one frame agree), that image's arrays, shared: read-only, so no one's can change.

    The slot holds colour rows bottom first, as OpenGL reads them; the image's colour
    is a view that puts the top row first, as pyrender's is.
    """
    import numpy as np

    from harness.render.image import RenderedImage

    if answer == "labels":
        return ring.labels(slot).copy()
    rows, depth, last = ring.color[slot], ring.depth[slot], ring.last
    if last is not None and _same(depth, last.depth) and _same(rows, np.flip(last.color, 0)):
        return RenderedImage(color=last.color, depth=last.depth)
    rows, depth = rows.copy(), depth.copy()
    rows.flags.writeable = depth.flags.writeable = False
    ring.last = RenderedImage(color=np.flip(rows, 0), depth=depth)
    return ring.last


def _same(slot: NDArray[Any], kept: NDArray[Any]) -> bool:
    """The same bytes (both C-ordered): every 16th row first, where frames that differ
    mostly do, then all of them as 8-byte words where they divide so (faster than
    numpy's element-wise test, and exact for floats: −0 is not +0)."""
    import numpy as np

    if not np.array_equal(slot[::16], kept[::16]):
        return False
    first, second = slot.reshape(-1).view(np.uint8), kept.reshape(-1).view(np.uint8)
    if first.size % 8 == 0:
        first, second = first.view(np.uint64), second.view(np.uint64)
    return bool(np.array_equal(first, second))


def _spawn(backend: str, first: int) -> _Child:
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    root = str(Path(__file__).resolve().parent.parent)  # this harness, wherever it is
    path = os.environ.get("PYTHONPATH")
    env = {**os.environ, "PYTHONPATH": root if not path else os.pathsep.join((root, path))}
    # -P: the current directory is not put first on the path, so no harness in it is
    # imported instead of this one
    command = [
        sys.executable,
        "-P",
        "-m",
        "harness.render.render_process",
        backend,
        str(theirs.fileno()),
    ]
    try:
        process = subprocess.Popen(
            command,
            pass_fds=(theirs.fileno(),),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,  # stdout is the command's; the child's stderr is shared
            env=env,
            process_group=0,  # a terminal's Ctrl-C is this process's alone, even at the start
        )
    except OSError as exc:
        ours.close()
        raise RendererUnavailable(f"cannot start the {backend} render process: {exc}") from None
    finally:
        theirs.close()
    return _Child(process=process, sock=ours, first=first)


def _kill(process: subprocess.Popen[bytes], *, wait: bool = True) -> None:
    """Kill and (with ``wait``) reap; a child stuck in the kernel (a GPU driver) is left
    to its reaper."""
    with contextlib.suppress(ProcessLookupError):
        process.kill()
    if wait:
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(_REAP_WITHIN)


_PROCESSES: dict[str, RenderProcess] = {}


def render_process(backend: str) -> RenderProcess:
    """This process's render process for ``backend``: started on the first call, kept,
    and its child started again now if it was let go (a ``check`` run again in this
    process starts its child as early as the first did)."""
    process = _PROCESSES.get(backend)
    if process is None:
        process = _PROCESSES[backend] = RenderProcess(backend)
        atexit.register(process.close)
    process._started()
    return process


def end_render_processes() -> None:
    """End this process's render processes and wait for them, so that their time is
    counted as this process's by whatever waits for it (``time``, a benchmark)."""
    for process in _PROCESSES.values():
        process.close()


# The child.


def serve(sock: socket.socket, backend: str) -> NoReturn:
    """Answer requests until the socket closes, then end the process at once."""
    from harness.render.heap import keep_freed_memory

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    keep_freed_memory()
    _warm_up(backend)
    rings: dict[Size, _Ring] = {}
    idle: deque[Callable[[], object]] = deque()  # work for while no request waits
    answers: list[tuple[str, Any]] = []  # answered, not yet sent
    held = ANSWERS_AT_ONCE  # how many of them may wait for more
    while True:
        if idle and not _readable(sock):
            with contextlib.suppress(Exception):  # a failure is told when a render asks for it
                idle.popleft()()
            continue
        try:
            data, fds, _, _ = socket.recv_fds(sock, _LIMIT, 1)
        except OSError:
            data = b""
        if not data:
            os._exit(0)  # this process's parent is gone
        answer: tuple[str, Any]
        try:
            message = pickle.loads(data)
            held = min(held, _answers_held(message, rings))
            answer = ("ok", _answer(message, fds, rings, backend, idle))
        except RendererUnavailable as exc:
            answer = ("unavailable", str(exc)[:2000])
        except Exception as exc:  # the parent reports it, naming the process
            answer = ("error", f"{type(exc).__name__}: {exc}"[:2000])
        answers.append(answer)
        if len(answers) < held and _readable(sock):
            continue  # answered together with the requests that wait
        try:
            sock.send(pickle.dumps(answers, pickle.HIGHEST_PROTOCOL))
        except OSError:
            os._exit(0)  # this process's parent is gone
        answers, held = [], ANSWERS_AT_ONCE


def _readable(sock: socket.socket) -> bool:
    """Something to read (or the other end closed), now: ``poll``, which, unlike
    ``select``, takes any file descriptor number (a process may hold thousands)."""
    poller = select.poll()
    poller.register(sock, select.POLLIN)
    return bool(poller.poll(0))


def _answers_held(message: tuple[Any, ...], rings: dict[Size, _Ring]) -> int:
    """How many answers may wait to be sent together with this request's.  An answer
    held keeps its slot from the renders ahead, so a small ring holds none: one held
    for every :data:`SLOTS_PER_ANSWER_HELD` slots (four at 256², none at 512²)."""
    kind, *rest = message
    ring = rings.get(rest[0]) if kind in ("render", "segment") else None
    if ring is None:
        return ANSWERS_AT_ONCE
    return max(min(ring.slots // SLOTS_PER_ANSWER_HELD, ANSWERS_AT_ONCE), 1)


def _warm_up(backend: str) -> None:
    """Import what rendering needs now, while the parent loads the scenes."""
    _without_what_rendering_never_uses()
    with contextlib.suppress(Exception):  # a failure is told when a render asks for it
        from harness.render.renderer import shared_renderer

        shared_renderer(backend)
        import pyrender  # noqa: F401

        import harness.render.stage  # noqa: F401


#: Packages that pyrender and trimesh import but the render process never uses, so it
#: does not load them.  trimesh imports scipy (0.2–0.3 s of this process's start, before
#: its first render) inside ``try``, as a soft dependency: without it, the functions
#: that need it fail (convex hulls, k-d trees, voxels) or take another way (connected
#: components through networkx), and the stage's box and sphere call none of them.
UNUSED_HERE = ("scipy",)


def _without_what_rendering_never_uses() -> None:
    """Let ``import pyrender`` skip what this process never uses.

    :data:`UNUSED_HERE` (unless already loaded) is marked absent in
    ``sys.modules``, so that an import of it fails and a probe
    (``importlib.util.find_spec``) finds nothing, as if it were not
    installed.  pyrender imports its on-screen viewer (pyglet: 0.1 s) with
    the package; this process never opens a window, so a stand-in takes the
    viewer's module's place.
    """
    for name in UNUSED_HERE:
        sys.modules.setdefault(name, None)  # type: ignore[arg-type]  # None: absent

    class Viewer:
        def __init__(self, *args: object, **kwargs: object) -> None:
            raise RuntimeError("pyrender's viewer is not loaded in the render process")

    stand_in = types.ModuleType("pyrender.viewer", "pyrender's viewer: not loaded here")
    stand_in.Viewer = Viewer  # type: ignore[attr-defined]
    sys.modules.setdefault("pyrender.viewer", stand_in)


def _answer(
    message: tuple[Any, ...],
    fds: list[int],
    rings: dict[Size, _Ring],
    backend: str,
    idle: deque[Callable[[], object]],
) -> Any:
    """Carry out one request; work left for later (a context's first render, which
    compiles its shaders) goes on ``idle``."""
    from harness.render.renderer import shared_renderer

    kind, *rest = message
    if kind == "ring":
        size, slots = rest
        rings[size] = _Ring(size, slots, fds[0])
        os.close(fds[0])
        return None
    renderer = shared_renderer(backend)
    if kind == "provenance":
        return renderer.provenance
    if kind == "open":
        renderer.open(rest[0])
        idle.append(functools.partial(renderer.warm, rest[0]))
        return None
    size, slot, transform, pivot = rest
    ring = rings[size]
    if kind == "segment":
        ring.labels(slot)[...] = renderer.segment(transform, pivot, size)
    else:
        renderer.render_into(transform, pivot, size, ring.color[slot], ring.depth[slot])
    return None


if __name__ == "__main__":
    serve(socket.socket(fileno=int(sys.argv[2])), sys.argv[1])

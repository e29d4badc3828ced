"""render.render_process: the renders of a child process, byte for byte, ahead of the judging."""

from __future__ import annotations

import errno
import importlib
import os
import pickle
import resource
import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Iterator
from multiprocessing.shared_memory import SharedMemory
from pathlib import Path

import numpy as np
import pytest

from harness.errors import RendererUnavailable, RenderFailed
from harness.geometry import matrices
from harness.render import render_process as render_process_module
from harness.render.image import RenderedImage
from harness.render.render_process import (
    RenderProcess,
    _Child,
    _Ring,
    _slots_for,
    end_render_processes,
    render_process,
)
from harness.render.renderer import PyrenderRenderer, RenderRequest, shared_renderer
from harness.timeout import WorkTimedOut, deadline
from tests.conftest import ROOT

pytestmark = pytest.mark.slow  # each test starts, kills or times out a render process

SIZES = [(64, 48), (96, 96)]


def requests(count: int, size: tuple[int, int] = (64, 48)) -> list[RenderRequest]:
    """A cube turning about a pivot, ``count`` steps of 7°."""
    pivot = (0.2, -0.1, 0.1)
    return [
        RenderRequest(
            matrices.rotation_about(
                matrices.matrix_from_axis_angle((1, 2, 3), 7.0 * i, degrees=True), pivot
            ),
            pivot,
            size,
        )
        for i in range(count)
    ]


def render(renderer: RenderProcess | PyrenderRenderer, request: RenderRequest) -> RenderedImage:
    return renderer.render(request.transform, request.pivot, request.size)


def same(image: RenderedImage, expected: RenderedImage) -> bool:
    return image.color.tobytes() == expected.color.tobytes() and (
        image.depth.tobytes() == expected.depth.tobytes()
    )


@pytest.fixture(scope="module")
def gl() -> PyrenderRenderer:
    return shared_renderer("osmesa")


@pytest.fixture
def process() -> Iterator[RenderProcess]:
    """A render process of the test's own, ended after it."""
    started = RenderProcess("osmesa")
    yield started
    started.close()


def rendered_once(process: RenderProcess) -> tuple[RenderRequest, _Child]:
    """A render done, and the child that did it."""
    one = requests(1)[0]
    render(process, one)
    child = process._child
    assert child is not None
    return one, child


def pid(process: RenderProcess) -> int:
    child = process._child
    assert child is not None
    assert child.process.pid is not None
    return child.process.pid


def test_renders_are_this_process_s_renders_byte_for_byte(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    mixed = [
        r for pair in zip(requests(6, SIZES[0]), requests(6, SIZES[1]), strict=True) for r in pair
    ]
    images = list(process.render_each(mixed))
    assert len(images) == len(mixed)
    for image, request in zip(images, mixed, strict=True):
        assert image.size == request.size
        assert same(image, render(gl, request))
    one = mixed[3]
    assert same(render(process, one), images[3])
    labels = process.segment(one.transform, one.pivot, one.size)
    assert labels.dtype == np.uint8
    assert np.array_equal(labels, gl.segment(one.transform, one.pivot, one.size))


def test_an_image_stays_as_it_was_when_its_slot_is_used_again(process: RenderProcess) -> None:
    """More renders than the ring has slots: every image is its own copy, read-only."""
    many = requests(80)
    images = list(process.render_each(many))
    first = render(process, many[0])
    assert same(images[0], first)
    assert not np.array_equal(images[0].color, images[1].color)
    with pytest.raises(ValueError, match="read-only"):
        images[0].color[0, 0, 0] = 1


def test_the_child_is_handed_the_requests_before_they_are_taken(process: RenderProcess) -> None:
    drawn: list[int] = []

    def lazily() -> Iterator[RenderRequest]:
        for number, request in enumerate(requests(10)):
            drawn.append(number)
            yield request

    images = process.render_each(lazily())
    next(images)
    assert len(drawn) == 10  # the ring of this size holds them all
    assert len(list(images)) == 9


def test_one_at_a_time_renders_between_the_renders_ahead(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    """A failing frame's re-render and segmentation, while the scene's renders are pending."""
    ahead = requests(20)
    images = process.render_each(ahead)
    taken = [next(images) for _ in range(5)]
    again = render(process, ahead[2])
    assert same(again, taken[2])
    taken += list(images)
    for image, request in zip(taken, ahead, strict=True):
        assert same(image, render(gl, request))


def test_renders_left_behind_when_a_scene_stops_early_are_dropped(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    ahead = requests(12)
    images = process.render_each(ahead)
    next(images)
    images.close()  # the rest were sent; their answers must not be taken for others'
    for request in ahead[-1:] + ahead[:2]:
        assert same(render(process, request), render(gl, request))
    for image, request in zip(process.render_each(ahead[:3]), ahead[:3], strict=True):
        assert same(image, render(gl, request))


def test_provenance_is_the_child_s_and_says_the_same(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    assert process.provenance == gl.provenance


def test_provenance_asked_with_the_context_is_asked_again_of_a_child_that_replaced_it(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    """``open`` asks for provenance without waiting for its answer; a child ended before
    it answered takes the question with it, and the next child is asked."""
    stopped = pid(process)
    os.kill(stopped, signal.SIGSTOP)  # it answers neither the context nor the provenance
    with pytest.raises(WorkTimedOut), deadline(0.5, "opening"):
        process.open((64, 48))
    assert process._child is None  # the wait was stopped: the child was ended
    assert process.provenance == gl.provenance
    assert pid(process) != stopped


@pytest.mark.parametrize(
    ("size", "room", "slots"),
    [
        ((1, 1), 1 << 40, 64),  # at most 64
        ((256, 256), 1 << 40, 64),  # 64 MiB hold 146 images of 448 KiB
        ((512, 512), 1 << 40, 36),  # and 36 of 1.75 MiB
        ((1024, 1024), 1 << 40, 9),  # and 9 of 7 MiB
        ((4096, 4096), 1 << 40, 2),  # none of 112 MiB: 2 all the same
        ((1024, 1024), 64 << 20, 4),  # half of a container's 64 MiB holds 4
        ((4096, 4096), 64 << 20, 0),  # and not one of these
    ],
)
def test_a_ring_holds_as_many_slots_as_its_memory_and_the_room_for_it_allow(
    size: tuple[int, int], room: int, slots: int
) -> None:
    assert _slots_for(size, room) == slots
    if slots:
        ring = _Ring(size, slots)
        try:
            assert ring.color.shape == (slots, size[1], size[0], 3)
            assert ring.depth.shape == (slots, size[1], size[0])
            seen = _Ring(size, name=ring.memory.name)  # as the child sees it
            assert seen.slots == slots
            seen.close(unlink=False)
        finally:
            ring.close()


def test_without_room_for_a_ring_the_renders_come_one_at_a_time_through_the_connection(
    process: RenderProcess, gl: PyrenderRenderer, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(render_process_module, "_room", lambda: 0)
    ahead = requests(4)
    for image, request in zip(process.render_each(ahead), ahead, strict=True):
        assert same(image, render(gl, request))
    child = process._child
    assert child is not None
    assert child.rings == {}


def test_a_ring_s_memory_is_reserved_as_it_is_made() -> None:
    """Its pages are allocated before a slot is written, so another process sizing its
    ring by ``/dev/shm``'s free space (:func:`_room`) sees them taken."""
    ring = _Ring((256, 256), 32)
    try:
        allocated = os.stat(f"/dev/shm/{ring.memory.name.lstrip('/')}").st_blocks * 512
        assert allocated >= 32 * 256 * 256 * 7 > 0
    finally:
        ring.close()


def test_a_ring_that_finds_the_room_taken_meanwhile_leaves_the_renders_to_the_connection(
    process: RenderProcess, gl: PyrenderRenderer, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every worker's render process makes rings: one made after another took the room
    is refused as it is made (ENOSPC), not by a SIGBUS once written."""
    refused: list[str] = []

    def full(fd: int, offset: int, length: int) -> None:
        refused.append(os.readlink(f"/proc/self/fd/{fd}"))  # the ring's file in /dev/shm
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "posix_fallocate", full)
    ahead = requests(4)
    for image, request in zip(process.render_each(ahead), ahead, strict=True):
        assert same(image, render(gl, request))
    child = process._child
    assert child is not None
    assert child.rings == {}
    assert len(refused) == 1  # a ring was made and refused, and not tried again a render
    assert not [path for path in refused if os.path.exists(path)]  # its memory was removed


def test_a_ring_of_another_size_gives_its_room_back_once_it_owes_nothing(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    list(process.render_each(requests(2, SIZES[0])))
    child = process._child
    assert child is not None
    small = child.rings[SIZES[0]]
    larger = requests(3, SIZES[1])
    for image, request in zip(process.render_each(larger), larger, strict=True):
        assert same(image, render(gl, request))
    assert list(child.rings) == [SIZES[1]]
    with pytest.raises(FileNotFoundError):
        SharedMemory(small.memory.name)  # unlinked


def test_a_time_limit_that_lands_while_an_image_is_copied_out_ends_the_child(
    process: RenderProcess, gl: PyrenderRenderer, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The answer was read and its slot is half copied: the child's ring and its order
    cannot be trusted, so it is ended, and the renders after are a new child's."""
    ahead = requests(8)
    copies = 0
    copy_out = _Ring.copy_out

    def copy_then_stop(ring: _Ring, slot: int) -> RenderedImage:
        nonlocal copies
        copies += 1
        if copies == 2:
            raise WorkTimedOut("the limit, while the second image is copied out")
        return copy_out(ring, slot)

    monkeypatch.setattr(_Ring, "copy_out", copy_then_stop)
    images = process.render_each(ahead)
    assert same(next(images), render(gl, ahead[0]))
    with pytest.raises(WorkTimedOut):
        next(images)
    assert process._child is None  # ended
    monkeypatch.undo()
    for image, request in zip(process.render_each(ahead[:3]), ahead[:3], strict=True):
        assert same(image, render(gl, request))


def test_a_child_that_dies_fails_the_render_waited_for_and_the_next_starts_a_new_one(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    one, _ = rendered_once(process)
    dead = pid(process)
    os.kill(dead, signal.SIGSTOP)  # it cannot answer the request below before it dies
    threading.Timer(0.3, os.kill, (dead, signal.SIGKILL)).start()
    with pytest.raises(RenderFailed, match="the osmesa render process was killed by SIGKILL"):
        render(process, one)
    image = render(process, one)
    assert pid(process) != dead
    assert same(image, render(gl, one))


def test_a_child_found_dead_while_it_owed_nothing_is_replaced_before_the_next_render(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    one, child = rendered_once(process)
    child.process.kill()
    child.process.join()
    assert same(render(process, one), render(gl, one))
    assert pid(process) != child.process.pid


def test_renders_owed_by_a_child_that_died_are_never_taken_from_the_next(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    """What the dead child answered before it died is served, each image its own
    request's; what it had not answered fails, and is never taken from the next child."""
    *ahead, one = requests(11)
    images = process.render_each(ahead)
    served = [next(images)]
    os.kill(pid(process), signal.SIGKILL)
    with pytest.raises(RenderFailed, match="killed by SIGKILL"):
        render(process, one)
    assert same(render(process, one), render(gl, one))  # the next child's
    failure = ""
    try:
        served.extend(images)
    except RenderFailed as exc:
        failure = str(exc)
    assert failure == "the osmesa render process was stopped" or len(served) == len(ahead)
    for image, request in zip(served, ahead, strict=False):
        assert same(image, render(gl, request))


def test_a_time_limit_stops_the_wait_and_ends_a_child_that_hangs(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    one, _ = rendered_once(process)
    hung = pid(process)
    os.kill(hung, signal.SIGSTOP)  # as if stuck in the driver
    started = time.monotonic()
    with pytest.raises(WorkTimedOut), deadline(0.5, "the hung render"):
        render(process, one)
    assert time.monotonic() - started < 5
    with pytest.raises(ProcessLookupError):
        os.kill(hung, 0)  # ended and reaped
    assert same(
        render(process, one),
        render(gl, one),
    )


def test_a_backend_that_cannot_start_is_told_in_one_line(
    capfd: pytest.CaptureFixture[str],
) -> None:
    broken = RenderProcess("vulkan")
    try:
        with pytest.raises(RendererUnavailable, match="backend 'vulkan' is not supported") as e:
            broken.provenance  # noqa: B018
    finally:
        broken.close()
    assert "\n" not in str(e.value)
    assert "Traceback" not in capfd.readouterr().err  # the child's stderr is this one's


def test_a_terminal_s_ctrl_c_as_the_child_starts_is_this_process_s_alone() -> None:
    """Ctrl-C goes to the terminal's whole process group; the child is not in it, so it
    cannot die of it (or print a traceback) while still importing."""
    script = textwrap.dedent(
        """
        import os, signal
        from harness.render.render_process import render_process
        signal.signal(signal.SIGINT, lambda *_: None)  # handled here (not ignored, which
        # a child would inherit): the child starts with the default, fatal one
        process = render_process("osmesa")
        os.killpg(os.getpgrp(), signal.SIGINT)  # at once: the child is still starting
        print(process.provenance.backend, flush=True)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True, text=True, cwd=ROOT, timeout=120, start_new_session=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "osmesa"
    assert "Traceback" not in done.stderr


def test_the_child_ignores_sigint_in_a_process_group_of_its_own(process: RenderProcess) -> None:
    process.provenance  # noqa: B018  (the child has started)
    child = pid(process)
    assert os.getpgid(child) == child != os.getpgrp()
    status = Path(f"/proc/{child}/status").read_text()
    ignored = int(next(line for line in status.splitlines() if line.startswith("SigIgn:"))[7:], 16)
    assert ignored & (1 << (signal.SIGINT - 1))


def test_the_child_imports_this_harness_not_one_in_the_current_folder(
    tmp_path: Path, process: RenderProcess
) -> None:
    shadow = tmp_path / "harness"
    shadow.mkdir()
    (shadow / "__init__.py").write_text("raise SystemExit('a harness in the current folder')\n")
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        fresh = RenderProcess("osmesa")
        try:
            assert fresh.provenance == process.provenance
        finally:
            fresh.close()
    finally:
        os.chdir(here)


def test_the_child_ends_itself_when_this_process_ends_however_it_ends() -> None:
    script = textwrap.dedent(
        """
        import os
        from harness.render.render_process import render_process
        process = render_process("osmesa")
        print(process.provenance.backend, process._child.process.pid, flush=True)
        os.kill(os.getpid(), 9)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == -signal.SIGKILL
    backend, child = done.stdout.split()
    assert backend == "osmesa"
    deadline_at = time.monotonic() + 10
    while alive(int(child)) and time.monotonic() < deadline_at:
        time.sleep(0.05)
    assert not alive(int(child))


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting for its reaper has ended)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def test_one_render_process_per_backend_and_process() -> None:
    assert render_process("osmesa") is render_process("osmesa")


def test_the_render_process_asked_for_again_starts_its_child_again_at_once() -> None:
    """``check`` run again in the same process (``main(argv)``) lets its child go at
    the end of each run; the next run's child starts as early as the first did."""
    shared = render_process("osmesa")
    shared.close(wait=False)
    assert render_process("osmesa")._child is not None


def test_a_child_whose_connection_is_past_file_descriptor_1023_renders(
    gl: PyrenderRenderer,
) -> None:
    """A parent may hold thousands of files: nothing waits on the connection with
    ``select``, which takes numbers below 1024 only."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard != resource.RLIM_INFINITY and hard < 1200:
        pytest.skip(f"this machine allows {hard} open files")
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, 1200), hard))
    held: list[int] = []
    try:
        while not held or held[-1] < 1100:
            held.append(os.open(os.devnull, os.O_RDONLY))
        high = RenderProcess("osmesa")
        try:
            child = high._child
            assert child is not None
            assert child.conn.fileno() >= 1024
            many = requests(6)
            images = list(high.render_each(many))
        finally:
            high.close()
    finally:
        for fd in held:
            os.close(fd)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    for image, request in zip(images, many, strict=True):
        assert same(image, render(gl, request))


def test_the_command_s_end_kills_and_reaps_its_render_processes() -> None:
    """What ``harness.cli.end_process`` calls: the child is waited for (its time is the
    command's), and so is one let go as a run ended; a later render, in a process that
    goes on, starts another."""
    shared = render_process("osmesa")
    one, let_go = rendered_once(shared)
    shared.close(wait=False)  # as check does when its run is done
    _, child = rendered_once(shared)
    end_render_processes()
    assert let_go.process.exitcode == -signal.SIGKILL
    assert child.process.exitcode == -signal.SIGKILL
    assert shared._child is None
    assert render(shared, one).size == one.size


def test_a_child_let_go_without_waiting_is_killed_now_and_reaped_by_the_next_close(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    one, child = rendered_once(process)
    process.close(wait=False)
    assert process._unreaped == [child.process]  # not waited for
    assert child.conn.closed
    assert same(render(process, one), render(gl, one))  # a new child renders
    process.close()
    assert process._unreaped == []
    assert child.process.exitcode == -signal.SIGKILL


def test_children_let_go_are_reaped_once_gone_without_waiting_for_a_close(
    process: RenderProcess,
) -> None:
    """A process that lets children go run after run (``main(argv)`` called again and
    again) holds no more than the last ones unreaped."""
    gone = []
    for _ in range(3):
        _, child = rendered_once(process)
        process.close(wait=False)
        while Path(f"/proc/{child.process.pid}/stat").read_text().split()[2] != "Z":
            time.sleep(0.01)  # killed, not yet reaped
        gone.append(child.process)
    assert process._unreaped == gone[-1:]
    for earlier in gone[:-1]:
        assert earlier.pid is not None
        with pytest.raises(ChildProcessError):
            os.waitpid(earlier.pid, os.WNOHANG)  # reaped already


def stage_arrays() -> list[bytes]:
    """Every array pyrender is given for the stage, node by node (each primitive's
    positions, normals, colours and indices, and the node's pose), in a fixed order."""
    from harness.render.stage import Stage

    stage = Stage()
    nodes = []
    for node in stage.scene.get_nodes():
        arrays = [np.asarray(stage.scene.get_pose(node))]
        for primitive in getattr(node.mesh, "primitives", ()):
            for name in ("positions", "normals", "color_0", "indices"):
                value = getattr(primitive, name)  # indices: None, unless indexed
                arrays.append(np.zeros(0) if value is None else np.asarray(value))
        nodes.append(b"".join(a.dtype.str.encode() + a.tobytes() for a in arrays))
    return sorted(nodes)


def test_the_child_loads_neither_pyrender_s_viewer_nor_scipy_and_renders_as_this_process_does(
    gl: PyrenderRenderer, tmp_path: Path
) -> None:
    """The render process's start: pyrender without its viewer (pyglet) and without scipy
    (trimesh's soft dependency), a context opened and warmed by a first render that is
    dropped; the stage is this process's array for array, the renders after are this
    process's byte for byte, and what was left out says why it cannot be used."""
    one = requests(1, (80, 56))[0]
    script = tmp_path / "child.py"
    script.write_text(
        textwrap.dedent(
            f"""
            import importlib.util, pickle, sys
            from harness.render.render_process import _without_what_rendering_never_uses
            _without_what_rendering_never_uses()
            import numpy as np
            import pyrender
            from harness.render.renderer import shared_renderer
            from tests.render.test_render_process import stage_arrays
            assert "pyglet" not in sys.modules, "pyglet was imported"
            assert sys.modules["scipy"] is None, "scipy was imported"
            assert importlib.util.find_spec("scipy") is None, "scipy was found"
            try:
                pyrender.Viewer(None)
            except RuntimeError as exc:
                print(exc)
            try:
                import scipy
            except ModuleNotFoundError as exc:
                print(exc)
            renderer = shared_renderer("osmesa")
            renderer.open((80, 56))
            renderer.warm((80, 56))
            image = renderer.render(np.array({one.transform.tolist()}), {one.pivot}, (80, 56))
            pixels = image.color.tobytes() + image.depth.tobytes()
            sys.stdout.buffer.write(pickle.dumps((stage_arrays(), pixels)))
            """
        )
    )
    done = subprocess.run(
        [sys.executable, str(script)],
        capture_output=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        timeout=60,
        check=True,
    )
    viewer, unused, answer = done.stdout.split(b"\n", 2)
    assert viewer == b"pyrender's viewer is not loaded in the render process"
    assert unused == b"import of scipy halted; None in sys.modules"
    arrays, pixels = pickle.loads(answer)
    assert arrays == stage_arrays()
    expected = render(gl, one)
    assert pixels == expected.color.tobytes() + expected.depth.tobytes()


def test_what_the_render_process_leaves_out_is_left_out_only_if_not_loaded_already(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """In a process that has loaded scipy already (this one: the judging needs it), it
    stays loaded, and importing more of it works."""
    import scipy

    monkeypatch.setitem(sys.modules, "scipy", scipy)  # put back, whatever happens
    monkeypatch.setitem(sys.modules, "pyrender.viewer", None)  # the stand-in: not here
    render_process_module._without_what_rendering_never_uses()
    assert sys.modules["scipy"] is scipy
    importlib.import_module("scipy.ndimage")


def test_each_size_is_warmed_once_however_often_its_context_is_opened(
    gl: PyrenderRenderer, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``run_unit`` opens the context before every scene: only the first warms it."""
    rendered: list[tuple[int, int]] = []
    monkeypatch.setattr(gl, "render_into", lambda *args: rendered.append(args[2]))
    for size in ((40, 24), (40, 24), (24, 40), (40, 24)):
        gl.warm(size)
    assert rendered == [(40, 24), (24, 40)]


def test_a_time_limit_that_ends_a_scene_midway_leaves_the_renders_after_it_right(
    process: RenderProcess, gl: PyrenderRenderer
) -> None:
    """Wherever the signal lands (waiting, copying an answer out, or judging), what
    follows gets its own images."""
    ahead = requests(40)

    def judge_slowly() -> None:
        for _ in process.render_each(ahead):
            time.sleep(0.02)  # judging, slower than the child renders

    with pytest.raises(WorkTimedOut), deadline(0.3, "a slow scene"):
        judge_slowly()
    for request in (ahead[0], ahead[-1]):
        assert same(render(process, request), render(gl, request))

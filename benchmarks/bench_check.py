"""What ``harness check`` costs on top of rendering, at every size, and from a cold start.

    .venv/bin/python benchmarks/bench_check.py [--pairs P] [--only SECTION ...]

Every figure is a ratio against a baseline measured in the same run,
alternating the two (first one, then the other, then the other way round)
and taking medians; min, median and max are printed.  Sections:

``whole``  ``harness check`` as a process of its own against
           ``benchmarks/bare_render.py`` as a process of its own: the same
           renders at the same sizes by a script that never imports the
           harness (it reads the poses from a file the benchmark writes, so
           the harness's pose math counts as the harness's cost).  The bare
           script reads back as the harness does (``--direct-readback``),
           so that what the harness saves in pyrender's readback is not
           counted as less overhead; the default suite is also timed against
           the bare script reading back as pyrender does, and against one
           that loads no more than the harness's render process
           (``--lean-imports``: no pyglet, no scipy), which shows the
           harness's overhead apart from what its start saves that way.  Before timing,
           the bare script's pixels, both ways, are shown to be the
           harness's.
           On the default suite (goal ≤ 1.15), on a generated suite of
           ``--renders`` renders at 256² (goal ≤ 1.10), and at each of
           ``--sizes`` on generated scenes of ``--size-renders`` renders.
           At each size, two scenes, one of about four times as many renders
           as the other (200 and 48 at 1024², twice as many at half the
           side, so that their difference takes about as long to render at
           every size; at 1024² the larger is the scene above), are timed
           in the same rounds (the four commands in turn, reversed every
           other round), for the *marginal* ratio: what the renders between
           the two cost, check against bare, their starts and ends
           cancelled.  Its CPU ratio is check's CPU per render (rendering
           and judging) against the bare script's (rendering alone), size by
           size; its wall ratio adds what the judging takes from the
           renders' cores.  In those rounds ``check`` also reports its own
           process's CPU time (the judging) apart from its render
           process's (``REPORTING_OWN_CPU``), for a third figure measured
           within one command: the judging's CPU for the renders between
           the two scenes against their rendering's.
           Generated scenes are written to a temporary folder and their
           goldens made there by ``harness update``; like the default
           suite, one image in twenty is fully compared (a ``measure``
           check) and the rest agree bit for bit.
``cores``  The marginal figure of ``whole`` again, at every size, twice in
           the same rounds: with llvmpipe's own threads (a thread a core),
           and with llvmpipe rasterising on one thread in both commands
           (``LP_NUM_THREADS=1``, which check's render process inherits), so
           that the render keeps one of the machine's cores busy at every
           size, as it does of itself at 256², and the judging can have
           another: the judging's cost in wall time where it does not share
           llvmpipe's cores.  On a 2-core machine, a 1024² render with
           llvmpipe's own threads keeps about 1.4 cores busy (both while it
           rasterises), and there the marginal figure adds to the judging's
           cost what it takes from llvmpipe's threads.  Each row also gives
           check's extra wall time a render, (check's difference − the bare
           script's) / the renders between the two scenes, and the bare
           script's time a render: a ratio alone shrinks as the render it
           divides by grows.  Both sections remove ``LP_NUM_THREADS`` from
           the environment they were given, so that "llvmpipe's own
           threads" are its default.
``first``  Time to the first result: ``check`` of a one-frame scene (four
           renders), whole process, against the bare script rendering the
           same four images.  It bounds the time from process start to the
           first judged frame from above.
``list``   ``harness list`` of the default suite, whole process (goal < 0.4 s).
``inproc`` In one process: ``run_check`` on the default suite against a loop
           that builds the same poses and renders them on the harness's own
           renderer.
``memory`` Peak traced memory of ``check`` against the number of frames
           (goal: it does not grow with it).

Both processes run with Python's bytecode cache on, kept in the benchmark's
temporary folder, as an installed package has it: where the environment
sets ``PYTHONDONTWRITEBYTECODE`` (this machine does), every run of the
harness would otherwise compile its modules from source (about 45 ms),
which no installed harness pays.  The warm-up run of each pair fills it.

The table at the end is the one in docs/performance.md ("Today's figures").
"""

from __future__ import annotations

import argparse
import hashlib
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.frames import Pose
from harness.geometry.types import FloatArray
from harness.render.renderer import shared_renderer
from harness.rotations import AxisAngle
from harness.run.evidence import EvidenceFolder
from harness.run.runner import run_check, run_update
from harness.scene import Scene
from harness.scene.loader import LoadedScene, Suite, load_suite
from harness.store.golden import GoldenStore

ROOT = Path(__file__).resolve().parent.parent
BARE_SCRIPT = ROOT / "benchmarks" / "bare_render.py"
SECTIONS = ("whole", "cores", "first", "list", "inproc", "memory")
ENVIRONMENT = {**os.environ, "PYTHONPATH": str(ROOT), "PYOPENGL_PLATFORM": "osmesa"}


@dataclass(frozen=True)
class Timing:
    wall: float
    cpu: float  # all of the process's threads, llvmpipe's included
    own: float | None = None  # of that, check's own process (the judging), where reported


@dataclass
class Spread:
    """Timings of one command, repeated."""

    timings: list[Timing] = field(default_factory=list)

    def walls(self) -> list[float]:
        return [t.wall for t in self.timings]

    def cpus(self) -> list[float]:
        return [t.cpu for t in self.timings]

    def owns(self) -> list[float]:
        """Check's own process's CPU times (the judging)."""
        return [t.own for t in self.timings if t.own is not None]

    def rendering(self) -> list[float]:
        """Check's render processes' CPU times: all of its CPU time but its own."""
        return [t.cpu - t.own for t in self.timings if t.own is not None]


def spread(values: Sequence[float], digits: int = 2) -> str:
    """``median (min–max)``."""
    median = statistics.median(values)
    return f"{median:.{digits}f} ({min(values):.{digits}f}–{max(values):.{digits}f})"


# ---------------------------------------------------------------- processes


def run_process(argv: list[str], environment: Mapping[str, str] | None = None) -> Timing:
    """Run ``argv`` to completion (in :data:`ENVIRONMENT`, with ``environment`` over it);
    its wall time and the CPU time of it and its threads."""
    env = {**ENVIRONMENT, **(environment or {})}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv)}: exit {done.returncode}\n{done.stdout}{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    own = [float(line.split()[1]) for line in done.stderr.splitlines() if line.startswith(OWN_CPU)]
    return Timing(wall, cpu, own[-1] if own else None)


OWN_CPU = "own-cpu "
#: ``python -m harness`` as it is, but printing the CPU time of its own process (every
#: thread of the judging) once its render processes are reaped, before it ends: the rest
#: of its CPU time is theirs.
REPORTING_OWN_CPU = f"""
import resource, sys
import harness.cli as cli
from harness.run.invocation import python_m_harness
end_process = cli.end_process
def reporting(status):
    rendering = sys.modules.get("harness.render.render_process")
    if rendering is not None:
        rendering.end_render_processes()
    own = resource.getrusage(resource.RUSAGE_SELF)
    print("{OWN_CPU}" + str(own.ru_utime + own.ru_stime), file=sys.stderr)
    end_process(status)
cli.end_process = reporting
cli.run_as_process(python_m_harness())
"""


def reporting_own_cpu(argv: list[str]) -> list[str]:
    """``python -m harness ...`` (:func:`harness_argv`) as the same command that also
    reports its own process's CPU time (:data:`REPORTING_OWN_CPU`)."""
    assert argv[1:3] == ["-m", "harness"], argv
    return [argv[0], "-c", REPORTING_OWN_CPU, *argv[3:]]


def harness_argv(command: str, *args: str) -> list[str]:
    return [sys.executable, "-m", "harness", command, *args]


@dataclass(frozen=True)
class Workload:
    """A suite to check, and the file of poses the bare script renders for the same images."""

    label: str
    scenes: Path
    golden: Path
    out: Path
    poses: Path
    renders: int

    def check_argv(self) -> list[str]:
        return harness_argv(
            "check",
            "--scenes",
            str(self.scenes),
            "--golden",
            str(self.golden),
            "--out",
            str(self.out),
        )

    def bare_argv(self, *extra: str) -> list[str]:
        return [sys.executable, str(BARE_SCRIPT), str(self.poses), *extra]


def workload(label: str, scenes: Path, golden: Path, work: Path) -> Workload:
    """Write the poses of every image ``check`` renders, in its order, for the bare script."""
    suite = load_suite(scenes)
    assert not suite.failures, suite.failures
    poses, pivots, sizes = [], [], []
    for loaded in suite.scenes:
        for frame in loaded.scene.frames:
            for pose in frame.transforms().values():
                poses.append(pose)
                pivots.append(frame.pivot)
                sizes.append(loaded.scene.size)
    path = work / f"{label}.poses.npz"
    np.savez(path, poses=np.array(poses), pivots=np.array(pivots, float), sizes=np.array(sizes))
    return Workload(label, scenes, golden, work / f"{label}.out", path, len(poses))


def confirm_same_pixels(load: Workload, work: Path, limit: int = 64) -> None:
    """The bare script's first ``limit`` images are bit for bit the harness renderer's."""
    if _CONFIRMED.get(load, 0) >= limit:
        return
    data = np.load(load.poses)
    first = work / f"{load.label}.first.npz"
    np.savez(first, **{name: data[name][:limit] for name in ("poses", "pivots", "sizes")})
    digest = hashlib.sha256()
    for pose, pivot, (width, height) in zip(
        data["poses"][:limit], data["pivots"][:limit], data["sizes"][:limit], strict=True
    ):
        size = (int(width), int(height))
        image = shared_renderer("osmesa").render(pose, (pivot[0], pivot[1], pivot[2]), size)
        digest.update(np.ascontiguousarray(image.color).data)
        digest.update(np.ascontiguousarray(image.depth).data)
    for flags in ((), LIKE_FOR_LIKE, (*LIKE_FOR_LIKE, "--lean-imports")):
        bare = subprocess.run(
            [sys.executable, str(BARE_SCRIPT), str(first), "--digest", *flags],
            env=ENVIRONMENT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        if bare != digest.hexdigest():
            raise SystemExit(
                f"{load.label}: bare_render.py {' '.join(flags)} renders other pixels "
                "than the harness"
            )
    _CONFIRMED[load] = limit


@dataclass(frozen=True)
class Paired:
    """``check`` and the bare script, timed in alternating pairs."""

    label: str
    renders: int
    check: Spread
    bare: Spread

    def ratios(self) -> list[float]:
        return [c / b for c, b in zip(self.check.walls(), self.bare.walls(), strict=True)]

    def ratio(self) -> float:
        """Ratio of the median wall times."""
        return statistics.median(self.check.walls()) / statistics.median(self.bare.walls())

    def cpu_ratio(self) -> float:
        """Ratio of the median CPU times: steadier than wall time on a shared machine."""
        return statistics.median(self.check.cpus()) / statistics.median(self.bare.cpus())


#: The bare script reads back as the harness does (harness.render.readback, restated there):
#: what the harness saves in pyrender's readback is rendering done better, not overhead.
LIKE_FOR_LIKE = ("--direct-readback",)


def paired(load: Workload, pairs: int, bare_flags: Sequence[str] = LIKE_FOR_LIKE) -> Paired:
    check, bare = Spread(), Spread()
    run_process(load.check_argv())  # warm: page cache, compiled scene scripts
    run_process(load.bare_argv(*bare_flags))
    for i in range(pairs):
        order = [(check, load.check_argv()), (bare, load.bare_argv(*bare_flags))]
        for into, argv in order if i % 2 == 0 else order[::-1]:
            into.timings.append(run_process(argv))
    return Paired(load.label, load.renders, check, bare)


@dataclass(frozen=True)
class Marginal:
    """A small and a large workload of one size, timed in the same rounds."""

    small: Paired
    large: Paired

    def ratios(self, of: Callable[[Spread], list[float]]) -> list[float]:
        """Round by round: (check large − check small) / (bare large − bare small)."""
        return per_round(*self._check_and_bare(of))

    def ratio(self, of: Callable[[Spread], list[float]]) -> float:
        """The same of the medians."""
        return of_medians(*self._check_and_bare(of))

    def extra_per_render(self) -> float:
        """Check's extra wall time a render between the two workloads, of the medians."""
        large, small = self.large, self.small
        a, b, c, d = (
            statistics.median(s.walls()) for s in (large.check, small.check, large.bare, small.bare)
        )
        return ((a - b) - (c - d)) / (large.renders - small.renders)

    def bare_per_render(self) -> float:
        """The bare script's wall time a render between the two workloads, of the medians."""
        large, small = self.large.bare, self.small.bare
        renders = self.large.renders - self.small.renders
        return (statistics.median(large.walls()) - statistics.median(small.walls())) / renders

    def judging_shares(self) -> list[float]:
        """Round by round, within check alone: the judging's CPU time for the renders
        between the two workloads, against its render process's for them."""
        return per_round(*self._judging_and_rendering())

    def judging_share(self) -> float:
        """The same of the medians."""
        return of_medians(*self._judging_and_rendering())

    def _check_and_bare(self, of: Callable[[Spread], list[float]]) -> Differences:
        large, small = self.large, self.small
        return of(large.check), of(small.check), of(large.bare), of(small.bare)

    def _judging_and_rendering(self) -> Differences:
        large, small = self.large.check, self.small.check
        return large.owns(), small.owns(), large.rendering(), small.rendering()


#: Four series of a marginal figure: the large and small workloads' of what is divided,
#: then of what divides it.
Differences = tuple[list[float], list[float], list[float], list[float]]


def per_round(
    large: list[float], small: list[float], large_by: list[float], small_by: list[float]
) -> list[float]:
    """Round by round: (large − small) / (large_by − small_by)."""
    rounds = zip(large, small, large_by, small_by, strict=True)
    return [(a - b) / (c - d) for a, b, c, d in rounds]


def of_medians(
    large: list[float], small: list[float], large_by: list[float], small_by: list[float]
) -> float:
    """(large − small) / (large_by − small_by) of the series' medians."""
    a, b, c, d = (statistics.median(series) for series in (large, small, large_by, small_by))
    return (a - b) / (c - d)


def marginal(small: Workload, large: Workload, pairs: int) -> Marginal:
    """Both workloads, check and bare, in turn, ``pairs`` rounds (see the module's
    docstring)."""
    (result,) = marginals(small, large, pairs, [{}])
    return result


def marginals(
    small: Workload, large: Workload, pairs: int, environments: Sequence[Mapping[str, str]]
) -> list[Marginal]:
    """:func:`marginal` in each of ``environments`` (over :data:`ENVIRONMENT`), all timed
    in the same rounds: each round runs every environment's four commands in turn, the
    order reversed every other round."""
    results, runs = [], []
    for environment in environments:
        result = Marginal(
            Paired(small.label, small.renders, Spread(), Spread()),
            Paired(large.label, large.renders, Spread(), Spread()),
        )
        results.append(result)
        runs += [
            (result.large.check, reporting_own_cpu(large.check_argv()), environment),
            (result.large.bare, large.bare_argv(*LIKE_FOR_LIKE), environment),
            (result.small.check, reporting_own_cpu(small.check_argv()), environment),
            (result.small.bare, small.bare_argv(*LIKE_FOR_LIKE), environment),
        ]
    checks = {id(r.large.check) for r in results} | {id(r.small.check) for r in results}
    for _, argv, environment in runs:  # warm: page cache, compiled scene scripts
        run_process(argv, environment)
    for i in range(pairs):
        for into, argv, environment in runs if i % 2 == 0 else runs[::-1]:
            timing = run_process(argv, environment)
            if id(into) in checks and timing.own is None:
                raise SystemExit(f"{' '.join(argv[3:])}: reported no {OWN_CPU.strip()} line")
            into.timings.append(timing)
    return results


def print_paired(result: Paired, goal: str) -> None:
    print(
        f"  {result.label}: {result.renders} renders; check {spread(result.check.walls())} s, "
        f"bare {spread(result.bare.walls())} s (wall, median (min–max))"
    )
    print(
        f"    ratio check/bare: {result.ratio():.3f} (medians; per pair "
        f"{spread(result.ratios(), 3)}); cpu {result.cpu_ratio():.3f}; goal {goal}"
    )


# ---------------------------------------------------------------- generated scenes

SCENE_SCRIPT = '''\
"""Generated by benchmarks/bench_check.py."""

from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, every_representation_agrees, measure

FRAMES = [
    Pose(name=f"f{{i:04d}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=360 * i / {frames}),
         pivot=(0.2, 0.0, 0.1))
    for i in range({frames})
]
SCENE = Scene(
    name="{name}",
    size=({size}, {size}),
    frames=FRAMES,
    checks=[
        *every_representation_agrees(FRAMES),
        *(measure(f"f{{i - 1:04d}}", f"f{{i:04d}}") for i in range(5, {frames}, 5)),
    ],
)
'''


def generated_workload(label: str, size: int, renders: int, work: Path) -> Workload:
    """A scene of ``renders`` / 4 Pose frames at ``size``², goldens made by ``harness update``."""
    if label in _WORKLOADS:
        raise ValueError(f"{label}: generated already")
    scenes, golden = work / f"{label}.scenes", work / f"{label}.golden"
    scenes.mkdir()
    frames = max(1, renders // 4)  # a Pose renders four representations
    script = SCENE_SCRIPT.format(name=label, size=size, frames=frames)
    (scenes / f"{label}.py").write_text(script)
    run_process(harness_argv("update", "--scenes", str(scenes), "--golden", str(golden)))
    made = _WORKLOADS[label] = workload(label, scenes, golden, work)
    return made


_WORKLOADS: dict[str, Workload] = {}  # generated this run, by label
#: The workloads whose first images (how many) the bare script was shown to render bit
#: for bit as the harness does.
_CONFIRMED: dict[Workload, int] = {}


# ---------------------------------------------------------------- in process


def timed(work: Callable[[], object]) -> Timing:
    wall, cpu = time.perf_counter(), time.process_time()
    work()
    return Timing(time.perf_counter() - wall, time.process_time() - cpu)


def bare_loop(suite: Suite) -> tuple[Timing, Timing, int]:
    """The floor: build every pose of every frame (the same math ``check`` runs) and
    render each with nothing else.  Returns (pose time, render time, images)."""
    poses: list[tuple[tuple[int, int], FloatArray, tuple[float, float, float]]] = []

    def build() -> None:
        poses.extend(
            (loaded.scene.size, pose, frame.pivot)
            for loaded in suite.scenes
            for frame in loaded.scene.frames
            for pose in frame.transforms().values()
        )

    def render() -> None:
        gl = shared_renderer("osmesa")
        for size, pose, pivot in poses:
            target = gl._target(size)
            target.stage.place(pose, pivot)
            target.offscreen.render(target.stage.scene)

    return timed(build), timed(render), len(poses)


def full_check(suite: Suite, out: Path) -> Timing:
    evidence = EvidenceFolder(out, golden_root=ROOT / "golden")
    evidence.reset()
    outcome = []
    timing = timed(
        lambda: outcome.append(
            run_check(suite, [], GoldenStore(ROOT / "golden"), shared_renderer("osmesa"), evidence)
        )
    )
    assert outcome[0].exit_code == 0, "the suite must pass for the benchmark to mean anything"
    return timing


def in_process(repeat: int, work: Path) -> tuple[float, float, int]:
    """Prints the in-process figures; returns the median ratios to poses + renders and to
    renders alone, and the number of images."""
    suite = load_suite(ROOT / "scenes")
    bare_loop(suite)  # warm up: contexts, shaders, imports
    full_check(suite, work / "warm")
    posing, rendering, checked = [], [], []
    images = 0
    for i in range(repeat):
        pose_time, render_time, images = bare_loop(suite)
        posing.append(pose_time.wall)
        rendering.append(render_time.wall)
        checked.append(full_check(suite, work / f"inproc{i}").wall)
    with_poses = [c / (p + r) for c, p, r in zip(checked, posing, rendering, strict=True)]
    renders_alone = [c / r for c, r in zip(checked, rendering, strict=True)]
    print(f"in process, default suite: {images} images, {repeat} rounds (wall s)")
    print(f"  poses (four paths)   {spread(posing)}")
    print(f"  bare render loop     {spread(rendering)}")
    print(f"  run_check            {spread(checked)}")
    print(f"  ratio check/(poses + renders) {spread(with_poses, 3)}")
    print(f"  ratio check/renders alone     {spread(renders_alone, 3)}")
    return statistics.median(with_poses), statistics.median(renders_alone), images


def generated(frames: int) -> Suite:
    scene = Scene(
        name="long_spin",
        frames=[
            Pose(
                name=f"f{i:04d}",
                rotation=AxisAngle(axis=(1, 2, 0.5), angle=360 * i / frames),
                pivot=(0.2, 0, 0),
            )
            for i in range(frames)
        ],
    )
    return Suite(scenes=(LoadedScene(script=Path("generated.py"), scene=scene),), failures=())


def peak_memory(frames: int, work: Path) -> tuple[float, float]:
    suite = generated(frames)
    store = GoldenStore(work / f"golden{frames}")
    assert run_update(suite, [], store, shared_renderer("osmesa")).exit_code == 0
    evidence = EvidenceFolder(work / f"out{frames}", golden_root=store.root)
    evidence.reset()
    tracemalloc.start()
    start = time.perf_counter()
    assert run_check(suite, [], store, shared_renderer("osmesa"), evidence).exit_code == 0
    elapsed = time.perf_counter() - start
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20, elapsed


# ---------------------------------------------------------------- main


def row(name: str, renders: object, check: str, bare: str, ratio: str, cpu: str, goal: str) -> str:
    return f"| {name} | {renders} | {check} | {bare} | {ratio} | {cpu} | {goal} |"


def whole_process(args: argparse.Namespace, work: Path) -> list[str]:
    print("whole process, check against bare_render.py, alternating pairs:")
    default = workload("default", ROOT / "scenes", ROOT / "golden", work)
    confirm_same_pixels(default, work, limit=default.renders)
    pyrender_s_readback = "default suite, 256², bare reading back as pyrender does"
    lean = "default suite, 256², bare loading no more than the render process"
    loads: list[tuple[str, Workload, str, Sequence[str]]] = [
        ("default suite, 256²", default, "≤ 1.15", LIKE_FOR_LIKE),
        (pyrender_s_readback, default, "-", ()),
        (lean, default, "-", (*LIKE_FOR_LIKE, "--lean-imports")),
        (
            "generated, 256²",
            generated_workload("long", 256, args.renders, work),
            "≤ 1.10",
            LIKE_FOR_LIKE,
        ),
    ]
    table = []
    for name, load, goal, bare_flags in loads:
        if load is not default:
            confirm_same_pixels(load, work)
        table.append(shown(name, paired(load, args.pairs, bare_flags), goal))
    for size in (int(s) for s in args.sizes.split(",") if s):
        load = generated_workload(f"size{size}", size, args.size_renders, work)
        confirm_same_pixels(load, work)
        large, small = marginal_workloads(args, work, size)
        if large is not load:
            table.append(shown(f"generated, {size}²", paired(load, args.pairs), "-"))
        sized = marginal(small, large, args.pairs)
        if large is load:
            table.append(shown(f"generated, {size}²", sized.large, "-"))
        table.append(marginal_row(f"generated, {size}²", sized))
    return table


def marginal_workloads(
    args: argparse.Namespace, work: Path, size: int
) -> tuple[Workload, Workload]:
    """The large and small generated workloads of the marginal figure at ``size``, made
    once a run (the large one is the ``--size-renders`` scene at 1024²)."""
    made = _MARGINAL_WORKLOADS.get(size)
    if made is None:
        # the marginal renders take about as long at every size: twice as many at half the
        # side (a render's time grows more slowly than its pixels)
        renders = args.size_renders * max(1, 1024 // size)
        label = f"size{size}" if renders == args.size_renders else f"size{size}large"
        large = _WORKLOADS.get(label) or generated_workload(label, size, renders, work)
        small = generated_workload(f"size{size}small", size, large.renders // 4, work)
        for load in (large, small):
            confirm_same_pixels(load, work)
        made = _MARGINAL_WORKLOADS[size] = (large, small)
    return made


_MARGINAL_WORKLOADS: dict[int, tuple[Workload, Workload]] = {}


def marginal_row(name: str, sized: Marginal) -> str:
    """``sized`` printed, and its row of the whole-process table."""
    large, small = sized.large, sized.small
    walls, cpus = sized.ratios(Spread.walls), sized.ratios(Spread.cpus)
    shares = sized.judging_shares()
    print(
        f"    marginal, {name}, {small.renders} → {large.renders} renders: wall "
        f"{sized.ratio(Spread.walls):.3f} (medians; per round {spread(walls, 3)}); "
        f"cpu {sized.ratio(Spread.cpus):.3f} (per round {spread(cpus, 3)}); in check, "
        f"judging CPU / rendering CPU {sized.judging_share():.3f} "
        f"(per round {spread(shares, 3)}); check's extra wall time "
        f"{sized.extra_per_render() * 1e3:.2f} ms a render, bare "
        f"{sized.bare_per_render() * 1e3:.2f} ms a render"
    )
    return row(
        f"whole process: {name}, marginal: renders {small.renders + 1}–"
        f"{large.renders} (in check: judging CPU {sized.judging_share():.2f}× "
        f"rendering CPU, {min(shares):.2f}–{max(shares):.2f}; extra wall "
        f"{sized.extra_per_render() * 1e3:.2f} ms a render, bare "
        f"{sized.bare_per_render() * 1e3:.2f} ms)",
        large.renders - small.renders,
        "-",
        "-",
        f"**{sized.ratio(Spread.walls):.3f}** ({min(walls):.3f}–{max(walls):.3f})",
        f"{sized.ratio(Spread.cpus):.3f} ({min(cpus):.3f}–{max(cpus):.3f})",
        "-",
    )


#: llvmpipe's rasteriser threads in both commands of the ``cores`` section: one, so that
#: the render keeps one core busy at every size (as it does of itself at 256²).
ONE_RASTER_THREAD = {"LP_NUM_THREADS": "1"}


def one_raster_thread(args: argparse.Namespace, work: Path) -> list[str]:
    """The ``cores`` section: the marginal figure with llvmpipe's own threads and with
    :data:`ONE_RASTER_THREAD`, in the same rounds, at every size."""
    setting = " ".join(f"{k}={v}" for k, v in ONE_RASTER_THREAD.items())
    print(f"marginal, check against bare_render.py, llvmpipe's threads and {setting}:")
    table: list[str] = []
    for size in (int(s) for s in args.sizes.split(",") if s):
        large, small = marginal_workloads(args, work, size)
        threads, one = marginals(small, large, args.pairs, [{}, ONE_RASTER_THREAD])
        table.append(marginal_row(f"generated, {size}², llvmpipe's threads", threads))
        table.append(marginal_row(f"generated, {size}², one raster thread", one))
    return table


def shown(name: str, result: Paired, goal: str) -> str:
    """``result`` printed, and its row of the whole-process table."""
    print_paired(result, goal)
    per_pair = f"{min(result.ratios()):.3f}–{max(result.ratios()):.3f}"
    return row(
        f"whole process: {name}",
        result.renders,
        spread(result.check.walls()),
        spread(result.bare.walls()),
        f"**{result.ratio():.3f}** ({per_pair})",
        f"{result.cpu_ratio():.3f}",
        goal,
    )


def first_result(args: argparse.Namespace, work: Path) -> list[str]:
    print("time to the first result (one frame, whole process):")
    result = paired(generated_workload("first", 256, 4, work), args.pairs)
    print_paired(result, "-")
    extra = statistics.median(result.check.walls()) - statistics.median(result.bare.walls())
    print(f"    check of one frame takes {extra * 1e3:.0f} ms more than the bare script")
    return [
        row(
            "time to the first result: check of one frame",
            result.renders,
            spread(result.check.walls()),
            spread(result.bare.walls()),
            f"{result.ratio():.3f} ({extra * 1e3:+.0f} ms)",
            f"{result.cpu_ratio():.3f}",
            "-",
        )
    ]


def listing(args: argparse.Namespace) -> list[str]:
    runs = [run_process(harness_argv("list")).wall for _ in range(args.pairs + 1)][1:]
    python = [run_process([sys.executable, "-c", "pass"]).wall for _ in range(args.pairs)]
    print(f"harness list: {spread(runs)} s (python -c pass: {spread(python)} s); goal < 0.4 s")
    name = f"`harness list` (`python -c pass`: {statistics.median(python):.2f} s)"
    return [row(name, "-", spread(runs), "-", "-", "-", "< 0.4 s")]


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--pairs", type=int, default=5, help="alternating pairs per figure")
    parser.add_argument("--renders", type=int, default=1000, help="renders of the long suite")
    parser.add_argument("--sizes", default="256,512,1024", help="square sizes to compare")
    parser.add_argument("--size-renders", type=int, default=200, help="renders per size")
    parser.add_argument("--only", nargs="+", choices=SECTIONS, default=SECTIONS)
    args = parser.parse_args()
    table: list[str] = []
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch)
        ENVIRONMENT.pop("PYTHONDONTWRITEBYTECODE", None)
        ENVIRONMENT.pop("LP_NUM_THREADS", None)  # llvmpipe's own threads, unless set here
        ENVIRONMENT["PYTHONPYCACHEPREFIX"] = str(work / "pycache")
        if "whole" in args.only:
            table += whole_process(args, work)
        if "cores" in args.only:
            table += one_raster_thread(args, work)
        if "first" in args.only:
            table += first_result(args, work)
        if "list" in args.only:
            table += listing(args)
        if "inproc" in args.only:
            with_poses, alone, images = in_process(max(args.pairs, 3), work)
            ratio = f"{with_poses:.3f} (renders alone {alone:.3f})"
            name = "in process: run_check / (poses + renders)"
            table.append(row(name, images, "-", "-", ratio, "-", "-"))
        if "memory" in args.only:
            print("peak traced memory of check against frame count:")
            for count in (25, 100, 400):
                peak, elapsed = peak_memory(count, work)
                print(f"  {count:4d} frames  peak {peak:6.1f} MiB  ({elapsed:5.1f} s)")
    print()
    print(row("", "renders", "check s", "bare s", "wall ratio", "cpu ratio", "goal"))
    print(row("---", "---:", "---:", "---:", "---:", "---:", "---"))
    print("\n".join(table))


if __name__ == "__main__":
    main()

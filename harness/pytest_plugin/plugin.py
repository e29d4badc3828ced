"""pytest plugin: every frame of every scene is a test, judged as ``harness check`` judges it.

Registered through the ``pytest11`` entry point; importing :mod:`harness` never imports
it.  In: the ``--harness-*`` options (each also an ini key) and a test that asks for
``harness_frame``, parametrised over every ``scene/frame``; out: each frame's verdict,
``harness_frame.assert_ok()`` failing as ``harness check`` prints the frame and its
checks (:mod:`harness.results.text`), and ``results.json`` and the report.
"""

from __future__ import annotations

import os
import shutil
import sysconfig
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from harness.errors import HarnessError
from harness.render.backend import BACKENDS, default_backend, select_backend
from harness.results.oneline import one_line
from harness.timeout import DEFAULT_TIMEOUT

# The rest of the harness (numpy with it) is imported where it is used, so that an
# xdist controller, which collects and runs nothing, starts its workers without it.
if TYPE_CHECKING:
    from harness.render.provenance import Provenance
    from harness.results.model import CheckResult, FrameResult, SceneResult
    from harness.results.work import PlannedScene
    from harness.scene.loader import LoadedScene, Suite

OPTIONS = {
    "harness_scenes": ("scene scripts folder (default: scenes)", "scenes"),
    "harness_golden": ("golden images folder (default: golden)", "golden"),
    "harness_backend": (f"OpenGL backend, one of {', '.join(BACKENDS)}", None),
    "harness_out": ("evidence, results.json and the report (default: a temporary folder)", None),
    "harness_timeout": (f"seconds a scene's work may take (default {DEFAULT_TIMEOUT:g})", None),
}
UPDATE = "harness_update"
WORKERS = ".workers"  # under --harness-out: one folder per xdist worker, merged at the end


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("harness", "rendering regression harness")
    for name, (help_text, default) in OPTIONS.items():
        group.addoption(f"--{name.replace('_', '-')}", dest=name, default=None, help=help_text)
        parser.addini(name, help_text, default=default)
    help_text = "regenerate the goldens of the selected frames (only where every check holds)"
    group.addoption(
        "--harness-update", dest=UPDATE, action="store_true", default=None, help=help_text
    )
    parser.addini(UPDATE, help_text, type="bool", default=False)


def _setting(config: pytest.Config, name: str) -> str:
    value = config.getoption(name) or config.getini(name)
    if name == "harness_backend" and not value:
        return default_backend()
    return str(value or "")


def _path(config: pytest.Config, name: str) -> Path:
    path = Path(_setting(config, name))
    return path if path.is_absolute() else config.rootpath / path


def _updating(config: pytest.Config) -> bool:
    return bool(config.getoption(UPDATE) or config.getini(UPDATE))


def _timeout(config: pytest.Config) -> float:
    text = _setting(config, "harness_timeout")
    try:
        value = float(text) if text else DEFAULT_TIMEOUT
    except ValueError:
        value = -1.0
    if not 0 < value < float("inf"):
        raise pytest.UsageError(f"harness_timeout {text!r}: expected a number of seconds > 0")
    return value


def _worker_id(config: pytest.Config) -> str | None:
    workerinput: dict[str, Any] | None = getattr(config, "workerinput", None)
    return None if workerinput is None else str(workerinput["workerid"])


def pytest_configure(config: pytest.Config) -> None:
    """Settings that are wrong stop the session with one line, before any test runs."""
    backend = _setting(config, "harness_backend")
    if backend not in BACKENDS:
        raise pytest.UsageError(
            f"harness_backend {backend!r}: expected one of {', '.join(BACKENDS)}"
        )
    _timeout(config)
    if _setting(config, "harness_out") and _worker_id(config) is None:
        from harness.files.out_folder import claim_output_folder, reset_output_folder

        out = _path(config, "harness_out")
        try:  # the controller empties it before any xdist worker starts
            claim_output_folder(out, golden_root=_path(config, "harness_golden"))
            reset_output_folder(out)
        except HarnessError as exc:
            raise pytest.UsageError(f"--harness-out: {exc}") from None


@dataclass(frozen=True)
class Relocation:
    """An xdist worker's output folder, and ``--harness-out``, where the controller merges it
    at the end of the session."""

    worker: Path
    merged: Path


@dataclass(frozen=True, kw_only=True)
class FrameOutcome:
    """One frame's golden verdict and the results of every check that names it."""

    frame: FrameResult | None
    checks: tuple[CheckResult, ...]
    error: str = ""
    label: str = ""  # ``scene/frame``, the headline of ``error``
    moved: Relocation | None = None  # an xdist worker's: the paths it prints name the merged files

    def problems(self) -> list[str]:
        """Each problem as the CLI prints it: a headline, then indented details
        (:func:`harness.results.text.problem_lines`)."""
        from harness.results.model import FAILING
        from harness.results.text import INDENT, problem_lines

        lines = [f"ERROR   {self.label}", INDENT + self.error] if self.error else []
        results: list[FrameResult | CheckResult] = [self.frame] if self.frame else []
        for result in [*results, *self.checks]:
            if result.status in FAILING:
                lines += problem_lines(result)
        return [_indented(line, one_line(self.where(line))) for line in lines]

    def where(self, text: str) -> str:
        """``text`` with the paths into a worker's folder pointing where it is merged."""
        if self.moved is None:
            return text
        return text.replace(f"{self.moved.worker}{os.sep}", f"{self.moved.merged}{os.sep}")

    def assert_ok(self) -> None:
        __tracebackhide__ = True
        problems = self.problems()
        if problems:
            pytest.fail("\n".join(problems), pytrace=False)


def _indented(line: str, text: str) -> str:
    """``text``, the printable form of ``line``, with ``line``'s indent."""
    return line[: len(line) - len(line.lstrip(" "))] + text


_SUITE = pytest.StashKey["Suite | str"]()


def _suite(config: pytest.Config) -> Suite | str:
    """The scene scripts, loaded once per pytest run (at collection), or why they cannot be."""
    if _SUITE not in config.stash:
        from harness.scene.loader import load_suite

        select_backend(_setting(config, "harness_backend"))  # before any script imports OpenGL
        try:
            config.stash[_SUITE] = load_suite(_path(config, "harness_scenes"), _timeout(config))
        except HarnessError as exc:
            config.stash[_SUITE] = f"harness_scenes: {exc}"
    return config.stash[_SUITE]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "harness_frame" not in metafunc.fixturenames:
        return
    suite = _suite(metafunc.config)
    if isinstance(suite, str):  # reported once, as a usage error, after collection
        metafunc.parametrize("harness_frame", [], indirect=True)
        return
    params = [(s.scene.name, f.name) for s in suite.scenes for f in s.scene.frames]
    params += [(f.name, "") for f in suite.failures]
    ids = [f"{s}/{f}" if f else s for s, f in params]
    metafunc.parametrize("harness_frame", params, ids=ids, indirect=True)


_PLAN = pytest.StashKey["tuple[PlannedScene, ...]"]()


def _plan(config: pytest.Config, suite: Suite) -> tuple[PlannedScene, ...]:
    """The suite's work units (:func:`harness.run.dispatch.plan`), made once per session."""
    if _PLAN not in config.stash:
        from harness.run.dispatch import plan

        config.stash[_PLAN] = plan(suite, [])
    return config.stash[_PLAN]


def _groups(config: pytest.Config, suite: Suite) -> dict[str, str]:
    """Each ``scene/frame``'s xdist group: its work unit, or its scene when updating."""
    return {
        f"{u.scene}/{f}": u.scene if _updating(config) else u.key
        for s in _plan(config, suite)
        for u in s.units
        for f in u.frames
    }


def _param(item: pytest.Item) -> tuple[str, str] | None:
    callspec = getattr(item, "callspec", None)
    param = callspec.params.get("harness_frame") if callspec is not None else None
    if not isinstance(param, tuple):
        return None
    scene, frame = param
    return str(scene), str(frame)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Each frame's test joins its work unit's ``xdist_group`` (its scene's, when updating);
    an xdist worker writes each test's group to a file the controller's scheduler reads
    (:mod:`harness.pytest_plugin.unit_scheduling`), so that the ids stay ``scene/frame``."""
    if not any("harness_frame" in getattr(item, "fixturenames", ()) for item in items):
        return
    from harness.render.installed import require_pyopengl

    suite = _suite(config)
    if isinstance(suite, str):
        raise pytest.UsageError(suite)
    try:
        require_pyopengl()
    except HarnessError as exc:
        raise pytest.UsageError(str(exc)) from None
    groups = _groups(config, suite)
    by_id: dict[str, str] = {}
    for item in items:
        param = _param(item)
        if param is not None:
            name = "/".join(param)
            by_id[item.nodeid] = groups.get(name, param[0])
            item.add_marker(pytest.mark.xdist_group(by_id[item.nodeid]))
    workerinput: dict[str, Any] = getattr(config, "workerinput", {})
    if workerinput.get(_GROUPS):  # for the controller's scheduler: see pytest_configure_node
        from harness.pytest_plugin.unit_scheduling import write_groups

        write_groups(Path(workerinput[_GROUPS]), by_id)


def pytest_collection_finish(session: pytest.Session) -> None:
    """Remember which frames were selected (after -k, deselection …): they are the plan."""
    selected = [p for p in (_param(item) for item in session.items) if p is not None]
    session.config.stash[_SELECTED] = selected


_SELECTED = pytest.StashKey[list[tuple[str, str]]]()
_SESSION = pytest.StashKey["_Session"]()


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config: pytest.Config, log: Any) -> Any:
    """``-n N`` (``--dist load`` or ``loadgroup``) schedules by work unit, so a unit's frames
    share a worker (:mod:`harness.pytest_plugin.unit_scheduling`)."""
    if not _by_unit(config):
        return None
    from harness.pytest_plugin.unit_scheduling import UnitScheduling

    return UnitScheduling(config, log, groups=_groups_file(config))


def _by_unit(config: pytest.Config) -> bool:
    return config.getoption("dist") in ("load", "loadgroup")


def _groups_file(config: pytest.Config) -> Path:
    return _out_root(config) / WORKERS / "groups.json"


_GROUPS = "harness_groups"  # in an xdist worker's input: where it writes its tests' groups
_OUT_INPUT = "harness_out"  # in an xdist worker's input: the folder its results merge into


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node: Any) -> None:
    """A worker writes into the folder the controller merges into (``--harness-out`` or the
    controller's temporary one), and, scheduled by unit, tells the scheduler its tests'
    groups (see :func:`pytest_collection_modifyitems`)."""
    node.workerinput[_OUT_INPUT] = str(_out_root(node.config))
    if _by_unit(node.config):
        node.workerinput[_GROUPS] = str(_groups_file(node.config))


class _Session:
    """Runs each selected work unit once, on first use, and writes the results at the end.

    ``check``: a frame's test runs the frame's unit (all the checks that name
    the frame are within it).  ``update``: a scene's first test runs all of
    its selected units and commits the scene, keeping its other frames' goldens.
    """

    def __init__(self, config: pytest.Config, out: Path) -> None:
        from harness.run.dispatch import RunOptions
        from harness.run.evidence import EvidenceFolder
        from harness.run.invocation import Invocation
        from harness.scene.loader import Suite
        from harness.store.golden import GoldenStore

        suite = _suite(config)
        assert isinstance(suite, Suite), "reported at collection"
        self.suite, self.out = suite, out
        merged_into = _out_root(config)
        self.moved = Relocation(out, merged_into) if merged_into != out else None
        self.store = GoldenStore(_path(config, "harness_golden"))
        self.update = _updating(config)
        EvidenceFolder(out, golden_root=self.store.root).reset()
        self.options = RunOptions(
            command="update" if self.update else "check",
            golden=self.store.root,
            out=None if self.update else out,
            backend=_setting(config, "harness_backend"),
            timeout=_timeout(config),
            hints=Invocation(
                program=_program(),
                scenes=_path(config, "harness_scenes"),
                golden=self.store.root,
                backend=_setting(config, "harness_backend"),
                out=merged_into,  # the folder to accept from, once a worker's is merged
            ),
        )
        wanted = {f"{s}/{f}" for s, f in config.stash.get(_SELECTED, [])}
        self.plan = tuple(
            replace(
                p,
                units=tuple(
                    u for u in p.units if any(f"{p.scene}/{f}" in wanted for f in u.frames)
                ),
            )
            for p in _plan(config, suite)
        )
        self.plan = tuple(p for p in self.plan if p.units)
        self.wanted = wanted
        self.parts: dict[str, dict[str, SceneResult]] = {}  # scene -> unit key -> result
        self.updates: dict[str, SceneResult] = {}
        self.failures_seen: list[str] = []
        self.provenance: Provenance | None = None

    def outcome(self, scene: str, frame: str) -> FrameOutcome:
        failure = self.suite.failure(scene)
        if failure is not None:
            self.failures_seen.append(scene)
            return FrameOutcome(frame=None, checks=(), error=failure.message, label=scene)
        loaded = self.suite.get(scene)
        planned = next((p for p in self.plan if p.scene == scene), None)
        if loaded is None or planned is None:
            return FrameOutcome(
                frame=None, checks=(), error=f"unknown scene {scene!r}", label=scene
            )
        result = (
            self._update(loaded, planned) if self.update else self._check(loaded, planned, frame)
        )
        mine = next(f for f in result.frames if f.frame == frame)
        checks = tuple(c for c in result.checks if frame in c.frames)
        error = result.error
        if self.update and not result.written:
            error = "; ".join([*filter(None, [error]), *result.notes])
        return FrameOutcome(frame=mine, checks=checks, error=error, label=mine.label)

    def _check(self, loaded: LoadedScene, planned: PlannedScene, frame: str) -> SceneResult:
        from harness.run.dispatch import unit_task
        from harness.run.workers import failed_unit, remember_scene, run_unit

        unit = next(u for u in planned.units if frame in u.frames)
        parts = self.parts.setdefault(planned.scene, {})
        if unit.key not in parts:
            remember_scene(str(loaded.script), loaded.scene)
            outcome = run_unit(unit_task(loaded, unit.frames, self.options))
            if outcome.result.error:
                task = unit_task(loaded, unit.frames, self.options)
                outcome = failed_unit(task, loaded.scene, outcome.result.error)
            self.provenance = self.provenance or outcome.provenance
            parts[unit.key] = outcome.result
        return parts[unit.key]

    def _update(self, loaded: LoadedScene, planned: PlannedScene) -> SceneResult:
        from harness.run.dispatch import SceneRun
        from harness.run.workers import remember_scene, run_unit

        if planned.scene not in self.updates:
            selected = frozenset(f for f in planned.frames if f"{planned.scene}/{f}" in self.wanted)
            named = None if len(selected) == len(planned.frames) else selected
            run = SceneRun(loaded, list(planned.units), self.options, self.store, named=named)
            remember_scene(str(loaded.script), loaded.scene)
            for task in run.tasks:
                outcome = run_unit(task)
                self.provenance = self.provenance or outcome.provenance
                run.take(task, outcome)
            self.updates[planned.scene] = run.result()
        return self.updates[planned.scene]

    def finish(self) -> dict[str, Any]:
        """The session's run, as ``check`` would record it, written to ``results.json``;
        the document the file holds."""
        from harness.results.model import RunResult, SceneResult, write_results
        from harness.results.work import WorkRecord
        from harness.run.shard import goldens_digest
        from harness.run.units import reassemble

        scenes = [
            SceneResult(scene=f.name, script=str(f.script), error=f.message)
            for f in self.suite.failures
            if f.name in self.failures_seen
        ]
        ran: list[str] = []
        for planned in self.plan:
            loaded = self.suite.get(planned.scene)
            assert loaded is not None
            if planned.scene in self.updates:
                scenes.append(self.updates[planned.scene])
                ran += [u.key for u in planned.units]
            elif planned.scene in self.parts:
                parts = self.parts[planned.scene]
                keys = [u.key for u in planned.units if u.key in parts]
                scenes.append(reassemble(loaded.scene, planned.script, [parts[k] for k in keys]))
                ran += keys
        work = WorkRecord(
            shard=None,
            out=str(self.out),
            goldens_sha256=goldens_digest(self.store, [p.scene for p in self.plan]),
            plan=self.plan,
            units=tuple(ran),
            failures=tuple(dict.fromkeys(self.failures_seen)),
        )
        run = RunResult(
            command=self.options.command,
            scenes=tuple(scenes),
            provenance=self.provenance,
            work=work,
        )
        return write_results(run, self.out / "results.json")


_OUT = pytest.StashKey[Path]()


def _out_root(config: pytest.Config) -> Path:
    """Where the session's results end up: ``--harness-out``, or else a temporary folder
    (the controller's under xdist, handed to its workers), made on first use."""
    if _setting(config, "harness_out"):
        return _path(config, "harness_out")
    workerinput: dict[str, Any] = getattr(config, "workerinput", {})
    if _OUT_INPUT in workerinput:
        return Path(workerinput[_OUT_INPUT])
    if _OUT not in config.stash:
        factory: pytest.TempPathFactory = getattr(config, "_tmp_path_factory")  # noqa: B009
        config.stash[_OUT] = factory.mktemp("harness-out")
    return config.stash[_OUT]


def _out(config: pytest.Config) -> Path:
    out = _out_root(config)
    worker = _worker_id(config)
    return out if worker is None else out / WORKERS / worker


def _program() -> str:
    """The harness as the person running pytest can type it: ``harness`` when that is the
    console script of the interpreter running now, else ``python -m harness`` with it."""
    from harness.run.invocation import python_m_harness

    found = shutil.which("harness")
    mine = Path(sysconfig.get_path("scripts")) / "harness"
    if found is not None and os.path.abspath(found) == os.path.abspath(mine):
        return "harness"
    return python_m_harness()


@pytest.fixture(scope="session")
def harness_session(request: pytest.FixtureRequest) -> _Session:
    session = _Session(request.config, _out(request.config))
    request.config.stash[_SESSION] = session
    return session


@pytest.fixture
def harness_frame(request: pytest.FixtureRequest, harness_session: _Session) -> FrameOutcome:
    scene, frame = request.param
    outcome = replace(harness_session.outcome(scene, frame), moved=harness_session.moved)
    record = request.node.user_properties
    if outcome.frame is not None:
        record.append(("harness_status", str(outcome.frame.status)))
        if outcome.frame.metrics is not None:
            record += [(f"harness_{k}", v) for k, v in outcome.frame.metrics.to_dict().items()]
    for result in [outcome.frame, *outcome.checks]:
        if result is None:
            continue
        for path in result.evidence.paths().values():
            print(f"[[ATTACHMENT|{Path(outcome.where(str(path))).resolve()}]]")
    return outcome


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Write this process's results; the controller of an xdist run merges its workers'."""
    config = session.config
    harness = config.stash.get(_SESSION, None)
    if harness is not None:
        document = harness.finish()
        if _worker_id(config) is None:
            from harness.results.report import ResultsFile, build_report

            written = ResultsFile(path=harness.out / "results.json", document=document)
            build_report([written], harness.out)
            config.stash[_WRITTEN] = document
    if _worker_id(config) is not None:
        return
    if not (_setting(config, "harness_out") or _OUT in config.stash):
        return  # no folder was made: no harness test ran
    workers = _out_root(config) / WORKERS
    if workers.is_dir():
        golden = _path(config, "harness_golden")
        try:
            merged = _merge_workers(workers, golden, update=_updating(config))
        except HarnessError as exc:  # reported, not an internal error of the session
            reporter = config.pluginmanager.get_plugin("terminalreporter")
            if reporter is not None:
                reporter.write_line(f"harness: workers' results not merged: {exc}", red=True)
        else:
            if merged is not None:
                config.stash[_WRITTEN] = merged


_WRITTEN = pytest.StashKey[dict[str, Any]]()  # the results.json the session wrote (merged)


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: pytest.Config) -> None:
    """Where the results are, and, for an update, what it did to the goldens (as
    ``harness update`` says it)."""
    document = config.stash.get(_WRITTEN, None)
    if document is None or _worker_id(config) is not None:
        return
    out = _out_root(config)
    terminalreporter.section("harness")
    if document.get("command") == "update":
        for line in update_lines(document):
            terminalreporter.write_line(line)
    terminalreporter.write_line(f"results: {out / 'results.json'}")
    if (out / "index.html").is_file():
        terminalreporter.write_line(f"report:  {out / 'index.html'}")


def update_lines(document: dict[str, Any]) -> list[str]:
    """``ADDED``, ``CHANGED`` and ``REMOVED`` goldens of the written scenes of an update's
    ``results.json`` (:func:`harness.results.model.change_lines`), and a line per scene
    that was not written."""
    from harness.judge.compare import Metrics
    from harness.results.labels import record_label

    lines: list[str] = []
    for scene in document.get("scenes") or ():
        name = scene.get("scene", "")
        if not scene.get("updated"):
            lines.append(f"NOT WRITTEN {name}")
            continue
        for frame in scene.get("frames") or ():
            if frame.get("update") == "added":
                lines.append(f"ADDED   {record_label(frame)}")
            elif frame.get("update") == "changed":
                metrics = frame.get("metrics")
                against = (
                    f"against the old golden: {Metrics.from_dict(metrics).summary()}"
                    if metrics
                    else "the old golden could not be read"
                )
                lines.append(f"CHANGED {record_label(frame)}  {against}")
        lines += [f"REMOVED {name}/{removed}" for removed in scene.get("removed") or ()]
    changed = any(not line.startswith("NOT WRITTEN") for line in lines)
    return lines if changed else [*lines, "no golden added, changed or removed"]


def _merge_workers(workers: Path, golden: Path, *, update: bool) -> dict[str, Any] | None:
    """The xdist workers' folders become ``--harness-out`` itself, for a check as for an
    update (whose workers each wrote their own scenes' goldens)."""
    from harness.results.report import build_report, read_results
    from harness.run.merge import RESULTS, copy_evidence, merge, read_shard, write_merged
    from harness.run.shard import goldens_digest
    from harness.store.golden import GoldenStore

    out = workers.parent
    folders = sorted(p for p in workers.iterdir() if (p / RESULTS).is_file())
    if not folders:
        shutil.rmtree(workers)
        return None
    command = "update" if update else "check"
    digest = None
    if update:
        scenes = [p["scene"] for p in read_shard(folders[0], command).work["plan"]]
        digest = goldens_digest(GoldenStore(golden), scenes)
    document = merge(folders, out, partial=True, command=command, goldens_sha256=digest)
    copy_evidence(folders, out)
    write_merged(document, out)
    shutil.rmtree(workers)
    build_report([read_results(out)], out)
    return document


__all__ = ["FrameOutcome", "harness_frame", "harness_session"]

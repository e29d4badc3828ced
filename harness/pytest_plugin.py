"""pytest plugin: every frame of every scene is a test, judged as ``harness check`` judges it.

Registered through the ``pytest11`` entry point; importing :mod:`harness`
never imports this module, so the library does not depend on pytest.

Write a test that asks for ``harness_frame``; it is parametrised over every
``scene/frame``, and ``harness_frame.assert_ok()`` fails with the status,
metrics and evidence paths of the frame and of every check that involves it::

    def test_golden(harness_frame):
        harness_frame.assert_ok()

Options (each also an ini key without the dashes): ``--harness-scenes DIR``,
``--harness-golden DIR``, ``--harness-backend osmesa|egl``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from harness.backend import BACKENDS, default_backend, select_backend
from harness.evidence import EvidenceFolder
from harness.golden import GoldenStore
from harness.invocation import Invocation
from harness.loader import Suite, load_suite
from harness.oneline import one_line
from harness.render import shared_renderer
from harness.results import FAILING, CheckResult, FrameResult, SceneResult
from harness.runner import check_scene

OPTIONS = {
    "harness_scenes": ("scene scripts folder (default: scenes)", "scenes"),
    "harness_golden": ("golden images folder (default: golden)", "golden"),
    "harness_backend": (f"OpenGL backend, one of {', '.join(BACKENDS)}", None),
}


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("harness", "rendering regression harness")
    for name, (help_text, default) in OPTIONS.items():
        group.addoption(f"--{name.replace('_', '-')}", dest=name, default=None, help=help_text)
        parser.addini(name, help_text, default=default)


def _setting(config: pytest.Config, name: str) -> str:
    value = config.getoption(name) or config.getini(name)
    if name == "harness_backend" and not value:
        return default_backend()
    return str(value)


def _path(config: pytest.Config, name: str) -> Path:
    path = Path(_setting(config, name))
    return path if path.is_absolute() else config.rootpath / path


@dataclass(frozen=True, kw_only=True)
class FrameOutcome:
    """One frame's golden verdict and the results of every check that names it."""

    frame: FrameResult | None
    checks: tuple[CheckResult, ...]
    error: str = ""

    def problems(self) -> list[str]:
        lines = [self.error] if self.error else []
        results: list[FrameResult | CheckResult] = [self.frame] if self.frame else []
        lines += [result.line() for result in [*results, *self.checks] if result.status in FAILING]
        return [one_line(line) for line in lines]

    def assert_ok(self) -> None:
        __tracebackhide__ = True
        problems = self.problems()
        if problems:
            pytest.fail("\n".join(problems), pytrace=False)


_SUITE = pytest.StashKey[Suite]()


def _suite(config: pytest.Config) -> Suite:
    """The scene scripts, loaded once per pytest run (at collection) and reused."""
    if _SUITE not in config.stash:
        select_backend(_setting(config, "harness_backend"))  # before any script imports OpenGL
        config.stash[_SUITE] = load_suite(_path(config, "harness_scenes"))
    return config.stash[_SUITE]


class _Session:
    """Loads the suite once and checks each scene once, on first use."""

    def __init__(self, config: pytest.Config, out: Path) -> None:
        self.suite = _suite(config)
        self.store = GoldenStore(_path(config, "harness_golden"))
        self.backend = _setting(config, "harness_backend")
        self.evidence = EvidenceFolder(out, golden_root=self.store.root)
        self.evidence.reset()
        self.hints = Invocation(
            scenes=_path(config, "harness_scenes"), golden=self.store.root, backend=self.backend
        )
        self.results: dict[str, SceneResult] = {}

    def outcome(self, scene: str, frame: str) -> FrameOutcome:
        failure = self.suite.failure(scene)
        if failure is not None:
            return FrameOutcome(frame=None, checks=(), error=failure.message)
        loaded = self.suite.get(scene)
        if loaded is None:
            return FrameOutcome(frame=None, checks=(), error=f"unknown scene {scene!r}")
        if scene not in self.results:
            self.results[scene] = check_scene(
                loaded.scene,
                loaded.script,
                self.store,
                shared_renderer(self.backend),
                self.evidence,
                hints=self.hints,
            )
        result = self.results[scene]
        mine = next((f for f in result.frames if f.frame == frame), None)
        checks = tuple(c for c in result.checks if frame in c.frames)
        error = result.error or ("" if mine else f"{scene}/{frame}: was not judged")
        return FrameOutcome(frame=mine, checks=checks, error=error)


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "harness_frame" not in metafunc.fixturenames:
        return
    suite = _suite(metafunc.config)
    params = [(s.scene.name, f.name) for s in suite.scenes for f in s.scene.frames]
    params += [(f.name, "") for f in suite.failures]
    metafunc.parametrize(
        "harness_frame", params, ids=[f"{s}/{f}" if f else s for s, f in params], indirect=True
    )


@pytest.fixture(scope="session")
def harness_session(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> _Session:
    return _Session(request.config, tmp_path_factory.mktemp("harness-out"))


@pytest.fixture
def harness_frame(request: pytest.FixtureRequest, harness_session: _Session) -> FrameOutcome:
    scene, frame = request.param
    return harness_session.outcome(scene, frame)


__all__ = ["FrameOutcome", "harness_frame", "harness_session"]

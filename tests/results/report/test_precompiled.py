"""results.report.precompiled: the committed compiled templates are fresh, used, and never stale."""

from __future__ import annotations

from pathlib import Path

import jinja2
import pytest

from harness.results.report import read_results
from harness.results.report.cards import build_view
from harness.results.report.page import _environment, source_environment
from harness.results.report.precompiled import PrecompiledLoader, compile_all, read_compiled
from tests.report_project import failing_run


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return failing_run(tmp_path_factory.mktemp("precompiled")).out


def page(environment: jinja2.Environment, run: Path) -> str:
    report = build_view([read_results(run)], lambda path: path.name, lambda name, _: name)
    return environment.get_template("report.html.j2").render(report=report, inline={})


def test_the_committed_compiled_templates_are_those_of_the_templates() -> None:
    """If this fails, a template was edited: ``python -m harness.results.report.precompiled``."""
    assert read_compiled() == compile_all(source_environment())


def test_the_page_renders_from_the_compiled_templates_as_from_their_sources(
    run: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from_source = page(source_environment(), run)
    precompiled = source_environment(lambda sources: PrecompiledLoader(sources, read_compiled()))

    def no_compiling(*args: object, **kwargs: object) -> None:
        raise AssertionError("a precompiled template was compiled again")

    monkeypatch.setattr(precompiled, "compile", no_compiling)
    assert page(precompiled, run) == from_source
    assert "fail" in from_source  # a page of cards, not an empty one
    assert isinstance(_environment().loader, PrecompiledLoader)


def test_an_edited_template_is_compiled_from_its_source() -> None:
    sources = jinja2.DictLoader({"page.j2": "new {{ x }}"})
    stale = {"page.j2": {"sha256": "0" * 64, "python": "raise AssertionError('stale code')"}}
    environment = jinja2.Environment(loader=PrecompiledLoader(sources, stale))
    assert environment.get_template("page.j2").render(x=1) == "new 1"

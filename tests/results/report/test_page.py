"""The generated page: its structure, its links, its escaping, and the self-contained file."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import pytest

from harness.results.report import build_report, read_results
from tests.report_project import HOSTILE, HOSTILE_FILE, failing_run


class Page(HTMLParser):
    """Every start tag with its attributes, and the page's text."""

    def __init__(self, html: str) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.text: list[str] = []
        self.feed(html)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data: str) -> None:
        self.text.append(data)

    def cards(self) -> list[dict[str, str | None]]:
        return [a for _, a in self.tags if "card" in (a.get("class") or "").split()]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return failing_run(tmp_path_factory.mktemp("report")).out


def test_cards_come_in_order_with_the_failures_first(run: Path) -> None:
    page = Page(build_report([read_results(run)], run).read_text())
    assert [(c["data-status"], c["data-name"]) for c in page.cards()] == [
        ("fail", "contradiction/a:quaternion differ a:matrix"),
        ("fail", "tiny/a040"),
        ("fail", "tiny/a090"),
        ("error", f"{HOSTILE_FILE}/{HOSTILE_FILE}"),
        ("missing", "contradiction/a"),
        *[("pass", name) for name in _passes(page)],
    ]
    assert len(_passes(page)) == 12  # tiny's a000, and eleven agreements of both scenes
    passes = next(a for t, a in page.tags if a.get("id") == "passes")
    assert passes is not None
    assert "open" not in passes


def _passes(page: Page) -> list[str | None]:
    return [c["data-name"] for c in page.cards() if c["data-status"] == "pass"]


def test_images_are_relative_lazy_links_to_files_that_exist(run: Path, tmp_path: Path) -> None:
    out = tmp_path / "elsewhere"
    page_path = build_report([read_results(run)], out)
    images = [a for t, a in Page(page_path.read_text()).tags if t == "img"]
    assert images
    assert all(a.get("loading") == "lazy" for a in images)
    for image in images:
        source = image["src"] or ""
        assert not re.match(r"[a-z]+:", source)
        assert not source.startswith("/")
        assert (out / unquote(source)).resolve().is_file()
    assert sorted(p.name for p in out.iterdir()) == [
        "index.html",
        "report-files",
        "report.css",
        "report.js",
    ]


def test_nothing_on_the_page_refers_to_the_network(run: Path) -> None:
    page_path = build_report([read_results(run)], run)
    for name in ("index.html", "report.css", "report.js"):
        text = (page_path.parent / name).read_text()
        assert not re.search(r"https?:|//[a-z]|@import|url\(", text), name


def test_text_from_scripts_and_errors_shows_literally(run: Path) -> None:
    html = build_report([read_results(run)], run).read_text()
    page = Page(html)
    assert HOSTILE in "".join(page.text)  # shown as text, whole
    assert not [a for t, a in page.tags if t == "img" and a.get("src") == "x"]
    assert not [t for t, _ in page.tags if t in {"b", "i"}]
    assert "&lt;img src=x onerror=" in html


def test_a_self_contained_page_is_one_file(run: Path, tmp_path: Path) -> None:
    out = tmp_path / "ticket"
    page_path = build_report([read_results(run)], out, self_contained=True)
    assert [p.name for p in out.iterdir()] == ["index.html"]
    page = Page(page_path.read_text())
    sources = [a.get("src") or "" for t, a in page.tags if t == "img"]
    assert sources
    assert all(s.startswith("data:image/png;base64,") for s in sources)
    assert [a.get("src") for t, a in page.tags if t == "script"] == [None]
    assert not [a for t, a in page.tags if t == "link"]
    assert [t for t, _ in page.tags].count("style") == 1


def test_the_pose_plot_is_drawn_in_the_page_and_every_point_links_to_a_card(run: Path) -> None:
    page = Page(build_report([read_results(run)], run).read_text())
    (plot,) = [a for t, a in page.tags if t == "figure" and "pose-plot" in (a.get("class") or "")]
    assert plot["data-scene"] == "tiny"
    svgs = [a for t, a in page.tags if t == "svg" and a.get("role") == "img"]
    assert [a["aria-label"] for a in svgs] == ["pose error of tiny's frames"]
    ids = {a.get("id") for _, a in page.tags}
    points = [
        a["href"] or "" for t, a in page.tags if t == "a" and "point" in (a.get("class") or "")
    ]
    assert len(points) == 6  # tiny's three frames, in the turn's panel and the centre's
    assert all(href.startswith("#") and href[1:] in ids for href in points)
    pose = next(a for t, a in page.tags if t == "table" and a.get("class") == "pose")
    assert pose is not None  # tiny/a040's card tells its turn
    assert "1° about " in "".join(page.text)

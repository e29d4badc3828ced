"""The report in a real browser: Debian's chromium driven by Playwright, over ``file://``.

Playwright's own browser download is never used (``executable_path`` names
the system's chromium, which ``scripts/bootstrap.sh dev`` installs with apt).
Every interaction is judged by what is on screen: pixels of element
screenshots, or the page's own state.
"""

from __future__ import annotations

import io
import shlex
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from harness.cli import main
from harness.results.report import build_report, read_results
from harness.results.report.cards import ORDER
from harness.results.report.files import read_rgb
from tests.report_project import HOSTILE, HOSTILE_FILE, failing_run

CHROMIUM = Path("/usr/bin/chromium")

pytestmark = [
    pytest.mark.slow,  # each test drives chromium
    pytest.mark.skipif(
        not CHROMIUM.exists(),
        reason=f"{CHROMIUM} is absent: install Debian's chromium (scripts/bootstrap.sh dev does)",
    ),
]


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = failing_run(tmp_path_factory.mktemp("browser")).out
    return build_report([read_results(out)], out)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=str(CHROMIUM))
        yield chromium
        chromium.close()


class Visit:
    """A page of the report, with everything it logged and asked for."""

    def __init__(self, browser: Any, report: Path) -> None:
        self.context = browser.new_context(viewport={"width": 1400, "height": 900})
        self.context.grant_permissions(["clipboard-read", "clipboard-write"])
        self.page = self.context.new_page()
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(report.as_uri())

    def card(self, name: str) -> Any:
        return self.page.locator(f'.card[data-name="{name}"]')

    def pixels(self, locator: Any) -> np.ndarray[Any, Any]:
        return np.asarray(Image.open(io.BytesIO(locator.screenshot())).convert("RGB"))

    def current(self) -> str | None:
        value: str | None = self.page.evaluate(
            "document.querySelector('.card.current')?.dataset.name ?? null"
        )
        return value


@pytest.fixture
def visit(browser: Any, report: Path) -> Iterator[Visit]:
    opened = Visit(browser, report)
    yield opened
    opened.context.close()


def test_opens_over_file_with_no_console_errors_and_nothing_leaves_file(visit: Visit) -> None:
    page = visit.page
    page.locator("#passes summary").click()
    height = page.evaluate("document.body.scrollHeight")
    for y in range(0, height + 900, 400):  # bring every lazy image into view
        page.evaluate(f"window.scrollTo(0, {y})")
        page.wait_for_timeout(20)
    page.wait_for_load_state("load")
    assert visit.errors == []
    assert any(url.startswith("file://") and url.endswith(".png") for url in visit.requests)
    assert [u for u in visit.requests if not u.startswith(("file://", "data:"))] == []
    assert page.evaluate("Array.from(document.images).every(i => i.complete && i.naturalWidth)")


def test_a_self_contained_page_asks_for_nothing_but_itself(
    browser: Any, report: Path, tmp_path: Path
) -> None:
    single = build_report([read_results(report.parent)], tmp_path, self_contained=True)
    visit = Visit(browser, single)
    try:
        visit.page.locator("#passes summary").click()
        visit.page.evaluate("window.scrollTo(0, document.body.scrollHeight)")
        visit.page.wait_for_load_state("load")
        assert visit.errors == []
        assert [u for u in visit.requests if not u.startswith("data:")] == [single.as_uri()]
        assert visit.page.locator(".card.problem").count() == 5  # the script ran: filters work
        visit.page.select_option("#filter-scene", "tiny")
        assert visit.page.locator("main .card.problem:not([hidden])").count() == 2
    finally:
        visit.context.close()


def test_failures_come_first(visit: Visit) -> None:
    statuses = visit.page.eval_on_selector_all(".card", "cards => cards.map(c => c.dataset.status)")
    assert statuses[0] == "fail"
    assert statuses == sorted(statuses, key=ORDER.index)
    assert visit.page.locator("#passes").get_attribute("open") is None


def test_flip_shows_the_other_image_on_hover_and_on_f(visit: Visit) -> None:
    flip = visit.card("tiny/a040").locator(".flip .canvas")
    flip.scroll_into_view_if_needed()
    visit.page.mouse.move(0, 0)
    expected = visit.pixels(flip)
    flip.hover()
    hovered = visit.pixels(flip)
    assert (hovered != expected).any()
    visit.page.mouse.move(0, 0)
    assert (visit.pixels(flip) == expected).all()
    for _ in range(2):  # the second failure is tiny/a040
        visit.page.keyboard.press("j")
    assert visit.current() == "tiny/a040"
    visit.page.keyboard.press("f")
    flip.scroll_into_view_if_needed()
    visit.page.mouse.move(0, 0)
    assert (visit.pixels(flip) == hovered).all()


@pytest.mark.parametrize("kind", ["swipe", "onion"])
def test_swipe_and_onion_sliders_change_what_is_shown(visit: Visit, kind: str) -> None:
    card = visit.card("tiny/a040")
    canvas, slider = card.locator(f".{kind} .canvas"), card.locator(f".{kind}-slider")
    canvas.scroll_into_view_if_needed()
    seen = []
    for value in ("0", "50", "100"):
        slider.fill(value)
        seen.append(visit.pixels(canvas))
    assert (seen[0] != seen[1]).any()
    assert (seen[1] != seen[2]).any()
    assert (seen[0] != seen[2]).any()


def test_zoom_scales_every_pane_in_step(visit: Visit) -> None:
    card = visit.card("tiny/a040")
    canvases = card.locator(".canvas")
    before = visit.pixels(card.locator(".expected .scroll"))
    assert {canvases.nth(i).bounding_box()["width"] for i in range(canvases.count())} == {256}
    pixelated = "img => getComputedStyle(img).imageRendering"
    assert {i.evaluate(pixelated) for i in card.locator(".canvas img").all()} == {"pixelated"}
    card.locator(".zoom").fill("12")
    widths = {canvases.nth(i).bounding_box()["width"] for i in range(canvases.count())}
    assert widths == {64 * 12}
    assert (visit.pixels(card.locator(".expected .scroll")) != before).any()
    scrolls = card.locator(".scroll")
    scrolls.first.evaluate("s => { s.scrollLeft = 200; s.scrollTop = 150; }")
    visit.page.wait_for_function(
        "name => Array.from(document.querySelector(`.card[data-name='${name}']`)"
        ".querySelectorAll('.scroll')).every(s => s.scrollLeft === 200 && s.scrollTop === 150)",
        arg="tiny/a040",
    )


def test_keys_move_between_failures_and_skip_the_rest(visit: Visit) -> None:
    page = visit.page
    problems = page.eval_on_selector_all(".card.problem", "cards => cards.map(c => c.dataset.name)")
    assert len(problems) == 5
    header = page.locator("header.top").bounding_box()["height"]
    visited = []
    for key in ("j", "j", "ArrowDown", "j", "j", "j"):
        page.keyboard.press(key)
        visited.append(visit.current())
        top = page.locator(".card.current").bounding_box()["y"]
        assert header - 2 <= top < 900  # scrolled into view, below the sticky header
    assert visited == [*problems, problems[0]]  # wraps round
    page.keyboard.press("k")
    assert visit.current() == problems[-1]
    page.keyboard.press("ArrowUp")
    assert visit.current() == problems[-2]


def test_filters_by_scene_status_and_name(visit: Visit) -> None:
    page = visit.page

    def shown() -> list[str]:
        names: list[str] = page.eval_on_selector_all(
            "main .card:not([hidden])", "cards => cards.map(c => c.dataset.name)"
        )
        return names

    page.select_option("#filter-scene", "tiny")
    tiny = shown()
    assert tiny[:3] == ["tiny/a040", "tiny/a090", "tiny/a000"]
    assert len(tiny) == 3 + 9
    assert all(name.startswith("tiny/") for name in tiny)
    page.locator("#filters input[value=pass]").uncheck()
    assert shown() == ["tiny/a040", "tiny/a090"]
    page.fill("#filter-text", "A09")
    assert shown() == ["tiny/a090"]
    page.locator("body").click(position={"x": 5, "y": 5})
    page.keyboard.press("j")
    assert visit.current() == "tiny/a090"  # the keys visit only what is shown


def copy_accept_command(visit: Visit, name: str) -> str:
    """Click the card's copy button; what the clipboard then holds."""
    visit.card(name).locator("button.copy").click()
    visit.page.wait_for_function(
        "name => document.querySelector(`.card[data-name='${name}'] button.copy`)"
        ".textContent === 'copied'",
        arg=name,
    )
    copied: str = visit.page.evaluate("navigator.clipboard.readText()")
    return copied


def test_the_copied_accept_command_is_exactly_the_command(visit: Visit, report: Path) -> None:
    copied = copy_accept_command(visit, "tiny/a040")
    out = report.parent
    assert shlex.split(copied) == [
        *("harness", "accept", "--from", str(out), "tiny/a040"),
        *("--scenes", str(out.parent / "scenes"), "--golden", str(out.parent / "golden")),
    ]
    assert copied == visit.card("tiny/a040").locator(".accept-command").inner_text()


def test_the_copied_accept_command_works(
    browser: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    project = failing_run(tmp_path)  # its own project: accepting changes its goldens
    visit = Visit(browser, build_report([read_results(project.out)], project.out))
    try:
        words = shlex.split(copy_accept_command(visit, "tiny/a040"))
    finally:
        visit.context.close()
    assert words[:2] == ["harness", "accept"]
    capsys.readouterr()
    assert main(words[1:]) == 0, capsys.readouterr()
    promoted = read_rgb(project.golden / "tiny" / "a040.png")
    kept = read_rgb(project.out / "tiny" / "a040.actual.png")
    assert promoted is not None
    assert kept is not None
    assert (promoted == kept).all()
    assert main(["check", "tiny", *project.args("--out", str(tmp_path / "again"))]) == 1
    results = read_results(tmp_path / "again").document
    statuses = {f["frame"]: f["status"] for s in results["scenes"] for f in s["frames"]}
    assert statuses == {"a000": "pass", "a040": "pass", "a090": "fail"}  # only a040 accepted


def test_metacharacters_show_literally_and_inject_nothing(visit: Visit) -> None:
    page = visit.page
    error = visit.card(f"{HOSTILE_FILE}/{HOSTILE_FILE}")
    assert HOSTILE in error.locator(".message").inner_text()
    assert error.locator(".title").inner_text() == f"{HOSTILE_FILE}/{HOSTILE_FILE}"
    assert page.locator('img[src="x"]').count() == 0
    assert page.locator("main b, main i, header i").count() == 0
    assert page.title() != "pwned"
    assert HOSTILE_FILE in page.locator("#filter-scene").inner_text()


def test_the_pose_plot_is_drawn_and_its_points_open_the_cards(visit: Visit) -> None:
    page = visit.page
    plot = page.locator('.pose-plot[data-scene="tiny"]')
    assert plot.count() == 1  # tiny/a040 failed, told as a rotation; no other scene was
    assert page.locator(".pose-plot").count() == 1
    svg = plot.locator("svg")
    svg.scroll_into_view_if_needed()
    box = svg.bounding_box()
    assert box["width"] > 100
    assert box["height"] > 100
    drawn = visit.pixels(svg)
    red = (drawn[..., 0] > 150) & (drawn[..., 1] < 90) & (drawn[..., 2] < 90)
    green = (drawn[..., 1] > 90) & (drawn[..., 0] < 90) & (drawn[..., 2] < 90)
    assert red.sum() > 40  # a040's points and a090's crosses, in the failure's red
    assert green.sum() > 20  # a000's points, passing, at zero
    points = plot.locator("a.point")
    hrefs = [points.nth(i).get_attribute("href") for i in range(points.count())]
    frames = ["#r-frame--tiny--a000", "#r-frame--tiny--a040", "#r-frame--tiny--a090"]
    assert hrefs == frames * 2  # in frame order, in both panels: the turn's and the centre's
    assert page.evaluate(
        "ids => ids.every(id => document.getElementById(id.slice(1)) !== null)", hrefs
    )
    assert plot.locator("a.point.unknown").count() == 2  # a090: no pose recovered
    header = page.locator("header.top").bounding_box()["height"]
    plot.locator('a.point[href="#r-frame--tiny--a040"] circle').first.click()
    assert page.evaluate("location.hash") == "#r-frame--tiny--a040"
    assert visit.current() == "tiny/a040"
    top = visit.card("tiny/a040").bounding_box()["y"]
    assert header - 2 <= top < 900  # scrolled to the card, below the sticky header
    svg.scroll_into_view_if_needed()
    assert page.locator("#passes").get_attribute("open") is None
    plot.locator('a.point[href="#r-frame--tiny--a000"] circle').last.click()
    assert page.locator("#passes").get_attribute("open") is not None  # a pass's card opens
    assert visit.current() == "tiny/a000"
    assert page.locator(".card.current").is_visible()

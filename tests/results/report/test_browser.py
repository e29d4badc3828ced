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


VIEW = """viewer => {
  const zoom = Number(viewer.querySelector('.zoom').value);
  return {zoom, panes: Array.from(viewer.querySelectorAll('.scroll')).map(s => ({
    left: s.scrollLeft, top: s.scrollTop,
    x: (s.scrollLeft + s.clientWidth / 2) / zoom, y: (s.scrollTop + s.clientHeight / 2) / zoom,
    x0: s.scrollLeft / zoom, y0: s.scrollTop / zoom,
    x1: (s.scrollLeft + s.clientWidth) / zoom, y1: (s.scrollTop + s.clientHeight) / zoom}))};
}"""
"""The zoom and, for each pane, its scroll and the image region it shows, in image pixels."""


def view_of(visit: Visit, name: str) -> dict[str, Any]:
    view: dict[str, Any] = visit.card(name).locator(".viewer").evaluate(VIEW)
    return view


def boxes_of(visit: Visit, name: str) -> list[tuple[float, float, float, float]]:
    """The cluster boxes (x, y, width, height) in image pixels, largest cluster first."""
    rects = visit.card(name).locator(".expected rect.box")
    return [
        tuple(float(r.get_attribute(a)) for a in ("x", "y", "width", "height"))  # type: ignore[misc]
        for r in rects.all()
    ]


def assert_in_step(view: dict[str, Any]) -> None:
    first = view["panes"][0]
    assert len(view["panes"]) >= 6
    assert all((p["left"], p["top"]) == (first["left"], first["top"]) for p in view["panes"])


def test_at_16x_every_pane_shows_the_largest_cluster(visit: Visit, report: Path) -> None:
    name = "tiny/a090"
    card = visit.card(name)
    x, y, w, h = boxes_of(visit, name)[0]  # the largest cluster
    actual = read_rgb(report.parent / str(card.locator(".actual img").get_attribute("src")))
    assert actual is not None
    background = actual[0, 0]
    # the old anchor, the top-left corner, showed 16 × 16 pixels of background and nothing else
    assert (actual[:16, :16] == background).all()
    card.locator(".zoom").fill("16")
    view = view_of(visit, name)
    assert view["zoom"] == 16
    assert_in_step(view)
    for pane in view["panes"]:  # centred on the cluster, which is well inside the image
        assert abs(pane["x"] - (x + w / 2)) <= 1
        assert abs(pane["y"] - (y + h / 2)) <= 1
        assert pane["x0"] < x + w
        assert pane["x1"] > x
        assert pane["y0"] < y + h
        assert pane["y1"] > y
    for kind in ("expected", "actual", "diff"):
        shot = visit.pixels(card.locator(f".{kind} .scroll"))
        image = read_rgb(report.parent / str(card.locator(f".{kind} img").get_attribute("src")))
        assert image is not None
        far = np.abs(shot.astype(int) - image[0, 0].astype(int)).sum(axis=-1) > 30
        assert far.mean() > 0.1, kind  # not all background: the cluster and what is round it


def test_a_click_on_a_box_or_a_crop_centres_every_pane_there(visit: Visit) -> None:
    name = "tiny/a090"
    card = visit.card(name)
    card.locator(".expected .scroll").scroll_into_view_if_needed()
    boxes = boxes_of(visit, name)
    # a box other than the largest whose middle is on top there, so a real click reaches it
    index = card.locator(".pane.expected").evaluate(
        """pane => Array.from(pane.querySelectorAll('rect.box')).findIndex((r, i) => {
          const b = r.getBoundingClientRect();
          return i > 0 && b.width >= 8 && b.height >= 8 &&
            document.elementFromPoint(b.x + b.width / 2, b.y + b.height / 2) === r;
        })"""
    )
    assert index > 0
    x, y, w, h = boxes[index]
    card.locator(".expected rect.box").nth(index).click()
    view = view_of(visit, name)
    assert view["zoom"] > 4  # zoomed in, so that there is somewhere to centre
    assert_in_step(view)
    for pane in view["panes"]:
        assert abs(pane["x"] - (x + w / 2)) <= 0.5
        assert abs(pane["y"] - (y + h / 2)) <= 0.5
    crop = card.locator(".crops .crop").nth(1)
    left, top, scale = (
        float(str(crop.get_attribute(f"data-{a}"))) for a in ("left", "top", "scale")
    )
    crop.click(position={"x": 30, "y": 100})
    clicked = (left + (30 + 0.5) / scale, top + (100 + 0.5) / scale)  # in the crop's border
    view = view_of(visit, name)
    assert_in_step(view)
    for pane in view["panes"]:
        assert abs(pane["x"] - clicked[0]) <= 1
        assert abs(pane["y"] - clicked[1]) <= 1


def test_ctrl_wheel_and_plus_and_minus_zoom_about_the_pointer(visit: Visit) -> None:
    name = "tiny/a040"
    page = visit.page
    pane = visit.card(name).locator(".actual .scroll")
    pane.scroll_into_view_if_needed()
    box = pane.bounding_box()
    pointer = (box["x"] + 100.5, box["y"] + 120.5)
    under = """([pane, x, y]) => {
      const s = document.querySelector(pane), r = s.getBoundingClientRect();
      const zoom = Number(s.closest('.viewer').querySelector('.zoom').value);
      return [(s.scrollLeft + x - r.left - s.clientLeft) / zoom,
              (s.scrollTop + y - r.top - s.clientTop) / zoom];
    }"""
    selector = f'.card[data-name="{name}"] .actual .scroll'
    page.mouse.move(*pointer)
    start = page.evaluate(under, [selector, *pointer])
    zooms = []
    for step in ("wheel in", "+", "wheel out", "-", "="):
        if step.startswith("wheel"):
            page.keyboard.down("Control")
            page.mouse.wheel(0, -100 if step == "wheel in" else 100)
            page.keyboard.up("Control")
        else:
            page.keyboard.press(step)
        view = view_of(visit, name)
        zooms.append(view["zoom"])
        assert_in_step(view)
        now = page.evaluate(under, [selector, *pointer])
        assert abs(now[0] - start[0]) <= 0.5 / view["zoom"] + 1e-6, step
        assert abs(now[1] - start[1]) <= 0.5 / view["zoom"] + 1e-6, step
    assert zooms == [8, 16, 8, 4, 8]
    assert page.evaluate("window.visualViewport.scale") == 1  # Ctrl+wheel did not zoom the page


def test_crops_show_at_least_48_pixels_round_the_cluster(visit: Visit) -> None:
    crops = visit.page.locator(".crops .crop")
    assert crops.count() >= 3
    for crop in crops.all():
        scale = float(str(crop.get_attribute("data-scale")))
        size = crop.evaluate("c => [c.clientWidth, c.clientHeight]")
        assert size[0] >= 48 * scale
        assert size[1] >= 48 * scale


def test_the_swipe_shows_its_divider(visit: Visit) -> None:
    card = visit.card("tiny/a040")
    canvas, slider = card.locator(".swipe .canvas"), card.locator(".swipe-slider")
    canvas.scroll_into_view_if_needed()
    for value in (50, 25, 80):
        slider.fill(str(value))
        shot = visit.pixels(canvas)
        # columns white from top to bottom (a screenshot's edge row may be the border's)
        white = np.flatnonzero((shot >= 240).all(axis=-1).mean(axis=0) > 0.95)
        assert white.size, value
        assert abs(white.mean() - shot.shape[1] * value / 100) <= 2, value


def test_the_passed_section_follows_the_filters(visit: Visit) -> None:
    page = visit.page
    summary = page.locator("#passes summary")
    total = page.locator("#passes li.card").count()
    assert total > 10
    assert summary.inner_text() == f"{total} passed"

    def listed() -> list[str]:
        names: list[str] = page.eval_on_selector_all(
            "#passes li.card:not([hidden])", "cards => cards.map(c => c.dataset.name)"
        )
        return names

    page.select_option("#filter-scene", "tiny")
    summary.click()
    tiny = listed()
    assert 0 < len(tiny) < total
    assert all(name.startswith("tiny/") for name in tiny)
    assert page.locator("#passes li.card:visible").count() == len(tiny)
    assert summary.inner_text() == f"{len(tiny)} of {total} passed match the filters"
    page.fill("#filter-text", "a000:")
    assert listed()
    assert all(name.startswith("tiny/a000:") for name in listed())
    assert summary.inner_text() == f"{len(listed())} of {total} passed match the filters"
    page.locator("#filters input[value=pass]").uncheck()
    assert listed() == []
    assert summary.inner_text() == f"0 of {total} passed match the filters"
    page.locator("#filters input[value=pass]").check()
    page.fill("#filter-text", "")
    page.select_option("#filter-scene", "")
    assert summary.inner_text() == f"{total} passed"
    assert len(listed()) == total

"""Regenerate ``docs/report.png``: the report of a real failure, as Chromium shows it.

    .venv/bin/python scripts/make_report_screenshot.py

The ``spin`` scene is copied with its goldens into a scratch project, its
outside pivot moved by 0.03 along z (the change ``docs/visual-diff.png``
shows), and ``harness check`` run on it.  The report of that run is opened
in Debian's chromium (``/usr/bin/chromium``, through Playwright) and the
header and first failing frame are captured.
"""

from __future__ import annotations

import contextlib
import io
import shutil
import sys
import tempfile
from pathlib import Path

from harness.cli import main as harness
from harness.results.report import build_report, read_results

ROOT = Path(__file__).resolve().parent.parent
TARGET = ROOT / "docs" / "report.png"
MOVED = ("PIVOT_OUTSIDE = (0.8, 0.25, -0.2)", "PIVOT_OUTSIDE = (0.8, 0.25, -0.17)")
FRAME = "outside_135"


def failing_run() -> Path:
    """In the current folder: ``scenes/``, ``golden/`` and the check's ``out/``."""
    scenes, golden, out = Path("scenes"), Path("golden"), Path("out")
    scenes.mkdir()
    source = (ROOT / "scenes" / "spin.py").read_text()
    assert MOVED[0] in source, f"scenes/spin.py no longer has {MOVED[0]!r}"
    (scenes / "spin.py").write_text(source.replace(*MOVED))
    shutil.copytree(ROOT / "golden" / "spin", golden / "spin")
    with contextlib.redirect_stdout(io.StringIO()):
        status = harness(
            ["check", "--scenes", str(scenes), "--golden", str(golden), "--out", str(out)]
        )
    assert status == 1, "the moved pivot must make spin fail"
    return out


def screenshot(page: Path, target: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path="/usr/bin/chromium")
        tab = browser.new_page(viewport={"width": 1500, "height": 1200})
        tab.goto(page.as_uri())
        tab.fill("#filter-text", FRAME)
        card = tab.locator(f'.card[data-name="spin/{FRAME}"]')
        card.locator(".swipe-slider").fill("35")
        card.locator(".onion-slider").fill("70")
        card.locator("img").last.scroll_into_view_if_needed()
        tab.evaluate("window.scrollTo(0, 0)")
        tab.wait_for_function(
            "name => Array.from(document.querySelector(`.card[data-name='${name}']`)"
            ".querySelectorAll('img')).every(i => i.complete && i.naturalWidth)",
            arg=f"spin/{FRAME}",
        )
        box = card.bounding_box()
        tab.screenshot(path=str(target), full_page=True, clip={"x": 0, "y": 0, "width": 1500,
                                               "height": box["y"] + box["height"] + 8})  # fmt: skip
        browser.close()


def main() -> int:
    # in a scratch folder, so that the page shows the short relative paths a user would type
    with tempfile.TemporaryDirectory() as scratch, contextlib.chdir(scratch):
        out = failing_run()
        page = build_report([read_results(out)], out)
        screenshot(page.resolve(), TARGET)
    print(f"wrote {TARGET.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

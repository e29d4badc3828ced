"""Writing the report: the page from its jinja2 templates, and the files it points to.

Text reaches the page only through jinja2 with autoescaping on, so a scene's
message or name shows literally, whatever characters it holds.  Images are
linked by paths relative to the page and load lazily; a self-contained page
carries them as ``data:`` URIs and its CSS and JS inline, so one file is the
whole report.  Nothing on the page is fetched from anywhere else.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable
from importlib import resources
from pathlib import Path
from typing import Any
from urllib.parse import quote

import jinja2
import numpy as np
from numpy.typing import NDArray

from harness.results.report.cards import Report, build_view
from harness.results.report.files import data_uri, png_bytes, png_uri, write_rgb
from harness.results.report.sources import ResultsFile

PAGE = "index.html"
TEMPLATES = "templates"
ASSETS = ("report.css", "report.js")
#: Pictures the report computes (depth differences) go here, beside the page.
PICTURES = "report-files"


def write_report(files: Iterable[ResultsFile], out_dir: Path, *, self_contained: bool) -> Path:
    """Build the page for ``files`` in ``out_dir`` and return its path."""
    page_dir = os.path.abspath(out_dir)

    def link(path: Path) -> str:
        if self_contained:
            return data_uri(path)
        return quote(Path(os.path.relpath(os.path.abspath(path), page_dir)).as_posix())

    def picture(name: str, pixels: NDArray[np.uint8]) -> str:
        if self_contained:
            return png_uri(png_bytes(pixels))
        path = out_dir / PICTURES / name
        write_rgb(path, pixels)
        return link(path)

    report = build_view(files, link, picture)
    html = render_page(report, self_contained=self_contained)
    out_dir.mkdir(parents=True, exist_ok=True)
    page = out_dir / PAGE
    if not self_contained:
        for asset in ASSETS:
            _write_atomically(out_dir / asset, _asset(asset))
    _write_atomically(page, html)
    return page


def render_page(report: Report, *, self_contained: bool) -> str:
    """The HTML of ``report``; with ``self_contained`` the CSS and JS are inline."""
    inline: dict[str, Any] = {}
    if self_contained:
        inline = {"css": _asset("report.css"), "js": _asset("report.js")}
    return _environment().get_template("report.html.j2").render(report=report, inline=inline)


@functools.cache
def _environment() -> jinja2.Environment:
    """One environment a process, its compiled templates kept between processes by jinja2's
    own bytecode cache (in a folder of this user's, under the temporary directory); where
    that folder cannot be had, templates are compiled in each process."""
    try:
        cache: jinja2.BytecodeCache | None = jinja2.FileSystemBytecodeCache()
    except (OSError, RuntimeError):  # no safe folder of this user's to keep it in
        cache = None
    return jinja2.Environment(
        loader=jinja2.PackageLoader("harness.results.report", TEMPLATES),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        bytecode_cache=cache,
    )


def _asset(name: str) -> str:
    return (resources.files("harness.results.report") / name).read_text(encoding="utf-8")


def _write_atomically(path: Path, text: str) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text, encoding="utf-8")
    temporary.replace(path)

"""The report's view model: every result of every results file as one card.

A card holds only what the templates show, already formatted: nothing in a
template recomputes a verdict.  Cards come in the order a person needs them
(:data:`ORDER`): failures, errors, missing goldens, measured checks, then
passes; within a status, in the order the run produced them.  Only frames
and checks that did not pass carry images; a pass is a name and a status.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from harness.errors import UsageError
from harness.report.files import read_depth, read_rgb
from harness.report.pixels import Cluster, clusters, depth_difference_colours, differing_mask
from harness.report.sources import ResultsFile

ORDER = ("fail", "error", "missing", "measured", "pass")
#: Statuses the keyboard moves between.
PROBLEMS = frozenset({"fail", "error", "missing"})
#: The largest cluster's crop is drawn at most this many pixels on its longer side.
CROP_SIDE = 160
CROP_MARGIN = 2
#: Panes open at the zoom that draws the image about this many pixels wide.
FIT_SIDE = 256

Link = Callable[[Path], str]
"""Turns an evidence file into the URL the page uses (relative path or ``data:`` URI)."""
Picture = Callable[[str, Any], str]
"""Saves a computed ``(H, W, 3) uint8`` picture under a name and returns its URL."""


@dataclass(frozen=True, kw_only=True)
class MetricRow:
    name: str
    value: str
    limit: str = ""  # the tolerance it is judged by, "" when it only informs
    failed: bool = False


@dataclass(frozen=True, kw_only=True)
class Crop:
    """The largest cluster, drawn ``scale`` times larger: a window onto each image."""

    top: int
    left: int
    height: int
    width: int
    scale: int


@dataclass(frozen=True, kw_only=True)
class Images:
    """URLs of what a card shows; ``first``/``second`` label the expected and actual panes."""

    expected: str = ""
    actual: str = ""
    diff: str = ""
    depth: str = ""
    depth_scale: str = ""
    first: str = "expected"
    second: str = "actual"
    width: int = 0
    height: int = 0
    zoom: int = 1  # the zoom the panes open at
    boxes: tuple[Cluster, ...] = ()
    crop: Crop | None = None

    @property
    def both(self) -> bool:
        return bool(self.expected and self.actual and self.width)


@dataclass(frozen=True, kw_only=True)
class Card:
    id: str
    kind: str  # "frame", "check" or "scene"
    scene: str
    name: str
    status: str
    message: str = ""
    expect: str = ""  # a check's agree / differ / measure
    script: str = ""
    line: int | None = None
    rotation_gap: str = ""
    metrics: tuple[MetricRow, ...] = ()
    images: Images = field(default_factory=Images)
    accept_command: str = ""
    source: str = ""

    @property
    def problem(self) -> bool:
        return self.status in PROBLEMS


@dataclass(frozen=True, kw_only=True)
class SourceView:
    """A results file, for the header: where it is, what ran, and on what."""

    path: str
    command: str
    exit_code: str
    provenance: tuple[tuple[str, str], ...]


@dataclass(frozen=True, kw_only=True)
class Report:
    cards: tuple[Card, ...]
    sources: tuple[SourceView, ...]
    counts: tuple[tuple[str, tuple[tuple[str, int], ...]], ...]
    scenes: tuple[str, ...]

    @property
    def shown(self) -> tuple[Card, ...]:
        """Every card that is not a pass, in order."""
        return tuple(c for c in self.cards if c.status != "pass")

    @property
    def passes(self) -> tuple[Card, ...]:
        return tuple(c for c in self.cards if c.status == "pass")


def build_view(files: Iterable[ResultsFile], link: Link, picture: Picture) -> Report:
    """Cards of every result in ``files``; a frame or check in two files is a usage error."""
    files = list(files)
    check_unique(files)
    cards = [card for file in files for card in _cards(file, link, picture)]
    rank = {status: index for index, status in enumerate(ORDER)}
    cards.sort(key=lambda c: rank.get(c.status, len(ORDER)))
    return Report(
        cards=tuple(cards),
        sources=tuple(_source_view(file) for file in files),
        counts=_counts(cards),
        scenes=tuple(sorted({c.scene for c in cards})),
    )


def check_unique(files: Iterable[ResultsFile]) -> None:
    """Raise :class:`UsageError` naming the first frame, check or scene error in two files."""
    seen: dict[tuple[str, str], Path] = {}
    for file in files:
        for key in _keys(file.document):
            if key in seen:
                raise UsageError(
                    f"{key[1]} is in both {seen[key]} and {file.path}; "
                    "each frame and check may come from one results file only"
                )
            seen[key] = file.path


def _keys(document: dict[str, Any]) -> Iterable[tuple[str, str]]:
    for scene in document["scenes"]:
        if scene.get("error"):
            yield "scene", str(scene.get("scene", ""))
        for frame in scene.get("frames", []):
            yield "frame", f"{frame['scene']}/{frame['frame']}"
        for check in scene.get("checks", []):
            yield "check", f"{check['scene']}: {_check_name(check)}"


def _check_name(record: dict[str, Any]) -> str:
    return f"{record['first']} {record['expect']} {record['second']}"


def _counts(cards: list[Card]) -> tuple[tuple[str, tuple[tuple[str, int], ...]], ...]:
    rows = []
    for kind, title in (("frame", "frames"), ("check", "checks"), ("scene", "scene errors")):
        of_kind = [c for c in cards if c.kind == kind]
        counts = tuple((s, n) for s in ORDER if (n := sum(c.status == s for c in of_kind)))
        rows.append((f"{len(of_kind)} {title}", counts))
    return tuple(rows)


def _source_view(file: ResultsFile) -> SourceView:
    document = file.document
    provenance = document.get("provenance") or {}
    return SourceView(
        path=str(file.path),
        command=_command_line(document),
        exit_code=str(document.get("exit_code", "")),
        provenance=tuple((str(k), str(v)) for k, v in provenance.items()),
    )


def _command_line(document: dict[str, Any]) -> str:
    """``argv`` if the run recorded one, else the program and the command's name."""
    argv = document.get("argv")
    if isinstance(argv, list) and argv:
        return shlex.join(str(a) for a in argv)
    return f"{_program(document)} {document.get('command', '')}".strip()


def _program(document: dict[str, Any]) -> str:
    program = document.get("program")
    return program if isinstance(program, str) and program else "harness"


def _cards(file: ResultsFile, link: Link, picture: Picture) -> Iterable[Card]:
    for scene in file.document["scenes"]:
        name, script = str(scene.get("scene", "")), str(scene.get("script", ""))
        if scene.get("error"):
            yield Card(
                id=_id("scene", name),
                kind="scene",
                scene=name,
                name=name,
                status="error",
                message=str(scene["error"]),
                script=script,
                source=str(file.path),
            )
        for frame in scene.get("frames", []):
            yield _frame_card(file, frame, script, link, picture)
        for check in scene.get("checks", []):
            yield _check_card(file, check, script, link, picture)


def _frame_card(
    file: ResultsFile, record: dict[str, Any], script: str, link: Link, picture: Picture
) -> Card:
    scene, frame, status = str(record["scene"]), str(record["frame"]), str(record["status"])
    card = Card(
        id=_id("frame", scene, frame),
        kind="frame",
        scene=scene,
        name=frame,
        status=status,
        message=str(record.get("message", "")),
        script=script,
        line=record.get("line") if isinstance(record.get("line"), int) else None,
        source=str(file.path),
    )
    if status == "pass":
        return card
    evidence = record.get("evidence") or {}
    golden = evidence.get("golden")
    expected = file.locate(scene, f"{frame}.expected.png", golden)
    actual = file.locate(scene, evidence.get("actual"))
    depths = (
        file.locate(
            scene,
            evidence.get("golden_depth"),
            f"{frame}.expected.depth.exr",
            _depth_name(golden),
        ),
        file.locate(scene, evidence.get("actual_depth"), f"{frame}.actual.depth.exr"),
    )
    images = _images(
        link,
        picture,
        f"{scene}/{frame}",
        (expected, actual, file.locate(scene, evidence.get("diff"))),
        depths,
        record.get("tolerance") or {},
    )
    accept = ""
    if status in {"fail", "missing"} and images.actual:
        accept = _accept_command(file, record, f"{scene}/{frame}")
    return replace(card, images=images, accept_command=accept, metrics=_metrics(record))


def _check_card(
    file: ResultsFile, record: dict[str, Any], script: str, link: Link, picture: Picture
) -> Card:
    scene, status = str(record["scene"]), str(record["status"])
    first, second, expect = str(record["first"]), str(record["second"]), str(record["expect"])
    name = _check_name(record)
    gap = record.get("rotation_gap_deg")
    card = Card(
        id=_id("check", scene, first, expect, second),
        kind="check",
        scene=scene,
        name=name,
        status=status,
        message=str(record.get("message", "")),
        expect=expect,
        script=script,
        line=record.get("line") if isinstance(record.get("line"), int) else None,
        rotation_gap="" if gap is None or record.get("identical") else f"{gap:.4f}°",
        source=str(file.path),
    )
    if status == "pass":
        return card
    evidence = record.get("evidence") or {}
    images = _images(
        link,
        picture,
        f"{scene}/{first}__vs__{second}",
        tuple(file.locate(scene, evidence.get(k)) for k in ("golden", "actual", "diff")),
        (None, None),
        record.get("tolerance") or {},
    )
    images = replace(images, first=first, second=second)
    return replace(card, images=images, metrics=_metrics(record))


def _depth_name(golden: str | None) -> str | None:
    """``golden/s/f.png`` → ``golden/s/f.depth.exr``: where the golden store keeps depth."""
    return str(Path(golden).with_suffix(".depth.exr")) if golden else None


def _images(
    link: Link,
    picture: Picture,
    label: str,
    paths: tuple[Path | None, ...],
    depths: tuple[Path | None, Path | None],
    tolerance: dict[str, Any],
) -> Images:
    expected_path, actual_path, diff_path = paths
    links = Images(
        expected=link(expected_path) if expected_path else "",
        actual=link(actual_path) if actual_path else "",
        diff=link(diff_path) if diff_path else "",
    )
    expected = read_rgb(expected_path) if expected_path else None
    actual = read_rgb(actual_path) if actual_path else None
    shown = actual if actual is not None else expected
    if shown is None:
        return links
    height, width = shown.shape[:2]
    zoom = max(1, min(16, FIT_SIDE // max(width, height)))
    links = replace(links, width=width, height=height, zoom=zoom)
    if expected is None or actual is None or expected.shape != actual.shape:
        return links
    depth_e = read_depth(depths[0]) if depths[0] else None
    depth_a = read_depth(depths[1]) if depths[1] else None
    pair = None
    depth_url = depth_scale = ""
    if depth_e is not None and depth_a is not None and depth_e.shape == depth_a.shape:
        pair = (depth_e, depth_a)
        allowed = float(tolerance.get("max_depth_error", 0.0))
        colours, scale = depth_difference_colours(depth_e, depth_a, allowed)
        depth_url = picture(f"{label}.depth-difference.png", colours)
        depth_scale = f"{allowed:g} … {scale:.3g}"
    found = clusters(
        differing_mask(expected, actual, int(tolerance.get("color_threshold", 0)), pair)
    )
    return replace(
        links,
        depth=depth_url,
        depth_scale=depth_scale,
        boxes=tuple(found),
        crop=_crop(found[0], width, height) if found else None,
    )


def _crop(cluster: Cluster, width: int, height: int) -> Crop:
    top, left = max(cluster.top - CROP_MARGIN, 0), max(cluster.left - CROP_MARGIN, 0)
    bottom = min(cluster.bottom + CROP_MARGIN, height)
    right = min(cluster.right + CROP_MARGIN, width)
    side = max(bottom - top, right - left)
    return Crop(
        top=top,
        left=left,
        height=bottom - top,
        width=right - left,
        scale=max(1, min(16, CROP_SIDE // side)),
    )


def _metrics(record: dict[str, Any]) -> tuple[MetricRow, ...]:
    """Metrics beside the tolerance that judges them; ``failed`` marks the criterion broken."""
    metrics, tolerance = record.get("metrics"), record.get("tolerance") or {}
    if not metrics:
        return ()
    rows: list[MetricRow] = []
    pixels, allowed = metrics.get("differing_pixels"), tolerance.get("max_differing_pixels")
    judged = record.get("status") in {"fail", "pass"} and record.get("expect") != "differ"
    if pixels is not None:
        rows.append(
            MetricRow(
                name="differing pixels",
                value=f"{pixels} ({metrics.get('differing_fraction', 0):.3%})",
                limit="" if allowed is None else f"≤ {allowed}",
                failed=judged and allowed is not None and pixels > allowed,
            )
        )
    depth, depth_allowed = metrics.get("max_depth_error"), tolerance.get("max_depth_error")
    if depth is not None:
        rows.append(
            MetricRow(
                name="max depth error",
                value=f"{depth:.3g}",
                limit="" if depth_allowed is None else f"≤ {depth_allowed:g}",
                failed=judged and depth_allowed is not None and depth > depth_allowed,
            )
        )
    threshold = tolerance.get("color_threshold")
    informative = [
        ("coverage mismatch", metrics.get("coverage_mismatch"), "{}"),
        ("max colour error", metrics.get("max_color_error"), "{}"),
        ("rms", metrics.get("rms"), "{:.3f}"),
        ("psnr", metrics.get("psnr"), "{:.1f}"),
        ("ssim", metrics.get("ssim"), "{:.5f}"),
    ]
    for name, value, style in informative:
        if name == "psnr" and value is None:
            rows.append(MetricRow(name=name, value="∞"))
        elif value is not None and not (isinstance(value, float) and math.isnan(value)):
            limit = f"a pixel differs above {threshold}" if name == "max colour error" else ""
            rows.append(MetricRow(name=name, value=style.format(value), limit=limit))
    return tuple(rows)


def _accept_command(file: ResultsFile, record: dict[str, Any], target: str) -> str:
    """The record's own ``accept_command``, else one built from what the run recorded."""
    recorded = record.get("accept_command")
    if isinstance(recorded, str) and recorded:
        return recorded
    document = file.document
    words = [*shlex.split(_program(document)), "accept", "--from", str(file.folder)]
    options = document.get("options") or {}
    for option in ("scenes", "golden", "backend"):
        if options.get(option):
            words += [f"--{option}", str(options[option])]
    return shlex.join([*words, target])


def _id(*parts: str) -> str:
    """An HTML id from names: characters outside ``[A-Za-z0-9_-]`` become ``.XX`` hex."""
    text = "--".join(parts)
    return "r-" + "".join(
        c if c.isascii() and (c.isalnum() or c in "_-") else f".{ord(c):x}" for c in text
    )

"""The report's view model: every result of every results file as one card.

In: the results files; out: a :class:`Report` whose cards (:class:`Card`) hold only
what the templates show, already formatted, in the order a person needs them
(:data:`ORDER`; within a status, the run's order).  Only frames and checks that did
not pass carry images.  Each scene with a failure told as a rotation gets a plot of its
frames' pose errors (:mod:`harness.results.report.pose_plot`), linking to the cards.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from harness.errors import UsageError
from harness.results.labels import check_name, record_label
from harness.results.report.explanations import ExplanationView, explanation_view
from harness.results.report.metric_rows import MetricRow, metric_rows
from harness.results.report.panes import Images, Link, Picture, images_for
from harness.results.report.pose_plot import PlottedFrame, ScenePlot, scene_plots
from harness.results.report.sources import ResultsFile

ORDER = ("fail", "flaky", "error", "missing", "measured", "pass")
#: Statuses the keyboard moves between.
PROBLEMS = frozenset({"fail", "flaky", "error", "missing"})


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
    accept_command: str = ""  # as ``check`` recorded it; "" when there is none
    explanation: ExplanationView | None = None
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
    notes: tuple[tuple[str, str], ...] = ()  # (scene, note)
    orphans: tuple[tuple[str, str], ...] = ()  # (path, the command that removes it)


@dataclass(frozen=True, kw_only=True)
class Report:
    cards: tuple[Card, ...]
    sources: tuple[SourceView, ...]
    counts: tuple[tuple[str, tuple[tuple[str, int], ...]], ...]
    scenes: tuple[str, ...]
    plots: tuple[ScenePlot, ...] = ()  # the pose errors of each scene told as a rotation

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
    cards = _linked([card for file in files for card in _cards(file, link, picture)])
    plots = scene_plots(_frames_by_scene(cards))  # in the order the runs list them
    rank = {status: index for index, status in enumerate(ORDER)}
    cards.sort(key=lambda c: rank.get(c.status, len(ORDER)))
    return Report(
        cards=tuple(cards),
        sources=tuple(_source_view(file) for file in files),
        counts=_counts(cards),
        scenes=tuple(sorted({c.scene for c in cards})),
        plots=plots,
    )


def _frames_by_scene(cards: list[Card]) -> list[tuple[str, list[PlottedFrame]]]:
    """Each scene's frame cards, in the order the results list them, as the plot takes them."""
    scenes: dict[str, list[PlottedFrame]] = {}
    for card in cards:
        if card.kind == "frame":
            scenes.setdefault(card.scene, []).append(
                PlottedFrame(
                    name=card.name,
                    card_id=card.id,
                    status=card.status,
                    pose=card.explanation.pose if card.explanation else None,
                )
            )
    return list(scenes.items())


def _linked(cards: list[Card]) -> list[Card]:
    """The cards, each pose that shows another frame's golden linked to that frame's card."""
    ids = {f"{c.scene}/{c.name}": c.id for c in cards if c.kind == "frame"}
    linked = []
    for card in cards:
        why = card.explanation
        pose = why.pose if why else None
        if why is not None and pose is not None and pose.matches_frame in ids:
            pose = replace(pose, matches_id=ids[pose.matches_frame])
            card = replace(card, explanation=replace(why, pose=pose))
        linked.append(card)
    return linked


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
            yield "frame", record_label(frame)
        for check in scene.get("checks", []):
            yield "check", record_label(check)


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
        command=str(document.get("command", "")),
        exit_code=str(document.get("exit_code", "")),
        provenance=tuple((str(k), str(v)) for k, v in provenance.items()),
        notes=tuple(
            (str(scene.get("scene", "")), str(note))
            for scene in document["scenes"]
            for note in scene.get("notes") or ()
        ),
        orphans=tuple(
            (str(orphan["path"]), str(orphan["remove"])) for orphan in document.get("orphans", ())
        ),
    )


@dataclass(frozen=True, kw_only=True)
class _Origin:
    """Where a scene's records come from: the results file, the script and its ``SCENE =`` line."""

    file: ResultsFile
    script: str
    line: int | None


def _cards(file: ResultsFile, link: Link, picture: Picture) -> Iterable[Card]:
    for scene in file.document["scenes"]:
        name, script = str(scene.get("scene", "")), str(scene.get("script", ""))
        line = scene.get("line") if isinstance(scene.get("line"), int) else None
        origin = _Origin(file=file, script=script, line=line)
        if scene.get("error"):
            yield Card(
                id=_id("scene", name),
                kind="scene",
                scene=name,
                name=name,
                status="error",
                message=str(scene["error"]),
                script=script,
                line=line,
                source=str(file.path),
            )
        for frame in scene.get("frames", []):
            yield _frame_card(origin, frame, link, picture)
        for check in scene.get("checks", []):
            yield _check_card(origin, check, link, picture)


def _frame_card(origin: _Origin, record: dict[str, Any], link: Link, picture: Picture) -> Card:
    file = origin.file
    scene, frame, status = str(record["scene"]), str(record["frame"]), str(record["status"])
    card = Card(
        id=_id("frame", scene, frame),
        kind="frame",
        scene=scene,
        name=frame,
        status=status,
        message=str(record.get("message", "")),
        script=origin.script,
        line=origin.line,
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
    images = images_for(
        link,
        picture,
        f"{scene}/{frame}",
        (expected, actual, file.locate(scene, evidence.get("diff"))),
        depths,
        record.get("tolerance") or {},
        explain=status in ("fail", "flaky"),
    )
    return replace(
        card,
        images=images,
        accept_command=str(record.get("accept_command") or ""),
        metrics=metric_rows(record),
        explanation=explanation_view(record.get("explanation")),
    )


def _check_card(origin: _Origin, record: dict[str, Any], link: Link, picture: Picture) -> Card:
    file = origin.file
    scene, status = str(record["scene"]), str(record["status"])
    first, second, expect = str(record["first"]), str(record["second"]), str(record["expect"])
    name = check_name(first, expect, second)
    gap = record.get("rotation_gap_deg")
    card = Card(
        id=_id("check", scene, first, expect, second),
        kind="check",
        scene=scene,
        name=name,
        status=status,
        message=str(record.get("message", "")),
        expect=expect,
        script=origin.script,
        line=origin.line,
        rotation_gap="" if gap is None or record.get("identical") else f"{gap:.4f}°",
        source=str(file.path),
    )
    if status == "pass":
        return card
    evidence = record.get("evidence") or {}
    images = images_for(
        link,
        picture,
        f"{scene}/{first}__vs__{second}",
        tuple(file.locate(scene, evidence.get(k)) for k in ("golden", "actual", "diff")),
        (
            file.locate(scene, evidence.get("golden_depth")),
            file.locate(scene, evidence.get("actual_depth")),
        ),
        record.get("tolerance") or {},
        explain=status in ("fail", "flaky"),
    )
    images = replace(images, first=first, second=second)
    return replace(card, images=images, metrics=metric_rows(record))


def _depth_name(golden: str | None) -> str | None:
    """``golden/s/f.png`` → ``golden/s/f.depth.exr``: where the golden store keeps depth."""
    return str(Path(golden).with_suffix(".depth.exr")) if golden else None


def _id(*parts: str) -> str:
    """An HTML id from names: characters outside ``[A-Za-z0-9_-]`` become ``.XX`` hex."""
    text = "--".join(parts)
    return "r-" + "".join(
        c if c.isascii() and (c.isalnum() or c in "_-") else f".{ord(c):x}" for c in text
    )

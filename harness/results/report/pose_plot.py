"""The report's plot of each scene's recovered pose errors, frame by frame, as SVG.

In: each scene's frames in the run's order, with ``explanation.pose`` where a failure was
told as a rotation; out: a :class:`ScenePlot` of two panels sharing one axis of frames,
the turn's angle above and the centre's move below, every point linking to its frame's
card.  Only coordinates and words are made here; the template (``plots.html.j2``) draws
them, with nothing fetched and no plotting library.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from harness.results.report.explanations import PoseView

#: Pixels: left margin (the axes' labels), right margin, between frames (at most, at least).
LEFT, RIGHT, WIDEST, NARROWEST = 64, 16, 40, 6
#: Pixels: a panel's height, its top in the plot, and the plot's whole height.
PANEL = 64
TOPS = {"angle": 18, "centre": 118}
HEIGHT = 200
#: The plot is drawn about this wide, unless its frames need more room.
AIM = 640


@dataclass(frozen=True, kw_only=True)
class PlottedFrame:
    """One frame's result as the plot needs it (in the order the run lists them)."""

    name: str
    card_id: str
    status: str
    pose: PoseView | None


@dataclass(frozen=True, kw_only=True)
class Point:
    """A frame's point in one panel: where, what it says on hover, and the card it opens."""

    x: float
    y: float
    href: str
    title: str
    status: str
    told: bool  # a recovered figure (or a pass, at zero); False: a cross, nothing recovered
    low: float | None = None  # the bound's bar, top and bottom (panel coordinates)
    high: float | None = None


@dataclass(frozen=True, kw_only=True)
class Panel:
    name: str  # "angle" or "centre"
    label: str  # what its axis measures
    top: float
    baseline: float
    largest: str  # the figure at the panel's top
    points: tuple[Point, ...]
    path: str  # the line through its recovered points, in frame order (gaps where none)


@dataclass(frozen=True, kw_only=True)
class ScenePlot:
    scene: str
    width: int
    height: int
    left: int
    right: int
    panels: tuple[Panel, Panel]
    frames: int


def scene_plots(frames_by_scene: Iterable[tuple[str, list[PlottedFrame]]]) -> tuple[ScenePlot, ...]:
    """A plot per scene that has a frame told as a rotation; none for the others."""
    return tuple(
        _plot(scene, frames)
        for scene, frames in frames_by_scene
        if any(frame.pose is not None for frame in frames)
    )


def _plot(scene: str, frames: list[PlottedFrame]) -> ScenePlot:
    step = max(NARROWEST, min(WIDEST, AIM // max(len(frames), 1)))
    xs = [LEFT + step / 2 + i * step for i in range(len(frames))]
    width = int(LEFT + step * len(frames) + RIGHT)
    angles = [f.pose.angle_deg if f.pose else None for f in frames]
    reaches = [
        f.pose.centre_error + f.pose.offset_bound
        if f.pose and f.pose.centre_error is not None
        else None
        for f in frames
    ]
    angle_top = max((a for a in angles if a is not None), default=0.0) or 1.0
    centre_top = max((r for r in reaches if r is not None), default=0.0) or 1.0
    angle = _panel(
        "angle", "turn (°)", angle_top, f"{angle_top:.3g}°", frames, xs,
        [(a, None) for a in angles],
    )  # fmt: skip
    centre = _panel(
        "centre", "centre moved", centre_top, f"{centre_top:.2g}", frames, xs,
        [
            (f.pose.centre_error, f.pose.offset_bound) if f.pose else (None, None)
            for f in frames
        ],
    )  # fmt: skip
    return ScenePlot(
        scene=scene,
        width=width,
        height=HEIGHT,
        left=LEFT,
        right=width - RIGHT,
        panels=(angle, centre),
        frames=len(frames),
    )


def _panel(
    name: str,
    label: str,
    top_value: float,
    largest: str,
    frames: list[PlottedFrame],
    xs: list[float],
    values: list[tuple[float | None, float | None]],
) -> Panel:
    top = TOPS[name]
    baseline = top + PANEL

    def y(value: float) -> float:
        return round(baseline - PANEL * min(value, top_value) / top_value, 2)

    points, path, drawing = [], [], False
    for frame, x, (value, bound) in zip(frames, xs, values, strict=True):
        passed = frame.status == "pass"
        if value is None and not passed:
            points.append(_point(frame, x, baseline, name, told=False))
            drawing = False
            continue
        figure = 0.0 if value is None else value
        at = y(figure)
        low = high = None
        if bound:
            low, high = y(max(figure - bound, 0.0)), y(figure + bound)
        points.append(_point(frame, x, at, name, told=True, low=low, high=high))
        path.append(f"{'L' if drawing else 'M'}{x:g} {at:g}")
        drawing = True
    return Panel(
        name=name,
        label=label,
        top=top,
        baseline=baseline,
        largest=largest,
        points=tuple(points),
        path=" ".join(path),
    )


def _point(
    frame: PlottedFrame,
    x: float,
    y: float,
    panel: str,
    *,
    told: bool,
    low: float | None = None,
    high: float | None = None,
) -> Point:
    return Point(
        x=round(x, 2),
        y=y,
        href=f"#{frame.card_id}",
        title=f"{frame.name}: {_said(frame, panel)}",
        status=frame.status,
        told=told,
        low=low,
        high=high,
    )


def _said(frame: PlottedFrame, panel: str) -> str:
    """What a point says on hover: its figure, or why it has none."""
    pose = frame.pose
    if frame.status == "pass":
        return "passes"
    if pose is None:
        return f"{frame.status}, no pose recovered"
    if panel == "angle":
        return f"{frame.status}, turned {pose.turn}" + (f" about {pose.axis}" if pose.axis else "")
    if not pose.centre_offset:
        return f"{frame.status}, its centre cannot be compared"
    return f"{frame.status}, centre moved by {pose.centre_offset}"

"""harness.results.report.pose_plot: a scene's recovered pose errors as coordinates."""

from __future__ import annotations

import itertools

from harness.results.report.explanations import PoseView
from harness.results.report.pose_plot import NARROWEST, PlottedFrame, scene_plots


def told(name: str, angle: float, centre: float | None) -> PlottedFrame:
    pose = PoseView(
        angle_deg=angle,
        centre_error=centre,
        offset_bound=0.0,
        turn=f"{angle:g}°",
        axis="(0.000, 1.000, 0.000)",
        centre_offset="" if centre is None else f"({centre:.4f}, 0.0000, 0.0000)",
    )
    return PlottedFrame(name=name, card_id=f"r-frame--s--{name}", status="fail", pose=pose)


def passed(name: str) -> PlottedFrame:
    return PlottedFrame(name=name, card_id=f"r-frame--s--{name}", status="pass", pose=None)


def test_a_scene_without_a_recovered_pose_has_no_plot() -> None:
    failed = PlottedFrame(name="f", card_id="r", status="missing", pose=None)
    assert scene_plots([("s", [passed("a"), failed])]) == ()


def test_an_error_growing_with_the_angle_shows_as_a_rising_line() -> None:
    frames = [passed("f00"), *(told(f"f{i:02d}", 0.1 * i, 0.001 * i) for i in range(1, 6))]
    (plot,) = scene_plots([("s", frames)])
    for panel in plot.panels:
        ys = [point.y for point in panel.points]
        assert ys == sorted(ys, reverse=True)  # SVG's y grows downwards: the error grows
        assert ys[0] == panel.baseline
        assert ys[-1] == panel.top
        assert panel.path.startswith(f"M{panel.points[0].x:g} ")
        assert panel.path.count("L") == 5
    assert plot.panels[0].largest == "0.5°"
    assert plot.panels[1].largest == "0.005"


def test_many_frames_fit_at_the_narrowest_spacing() -> None:
    frames = [told(f"f{i:03d}", 1.0, 0.0) for i in range(400)]
    (plot,) = scene_plots([("s", frames)])
    xs = [point.x for point in plot.panels[0].points]
    assert min(b - a for a, b in itertools.pairwise(xs)) >= NARROWEST
    assert xs[-1] < plot.right
    assert plot.frames == 400

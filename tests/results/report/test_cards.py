"""The report's view model: order, merging, and what a real failure's card carries."""

from __future__ import annotations

import shlex
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from harness.errors import UsageError
from harness.results.report.cards import ORDER, Report, build_view
from harness.results.report.explanations import InputChange
from harness.results.report.files import write_rgb
from harness.results.report.panes import _crop
from harness.results.report.pixels import Cluster
from harness.results.report.sources import ResultsFile, read_results
from tests.report_project import failing_run

TOLERANCE = {"color_threshold": 8, "max_differing_pixels": 0, "max_depth_error": 1e-4}


def frame(scene: str, name: str, status: str, **extra: Any) -> dict[str, Any]:
    return {
        "scene": scene,
        "frame": name,
        "status": status,
        "tolerance": TOLERANCE,
        "message": "",
        "metrics": None,
        "evidence": {"golden": None, "actual": None, "diff": None},
        **extra,
    }


def check(scene: str, first: str, expect: str, status: str, **extra: Any) -> dict[str, Any]:
    return {
        "scene": scene,
        "first": first,
        "second": f"{first.split(':')[0]}:matrix",
        "expect": expect,
        "status": status,
        "tolerance": TOLERANCE,
        "rotation_gap_deg": 0.5,
        "identical": False,
        "metrics": None,
        "evidence": {"golden": None, "actual": None, "diff": None},
        **extra,
    }


def document(*scenes: dict[str, Any], **extra: Any) -> dict[str, Any]:
    return {"schema": 1, "command": "check", "exit_code": 1, "scenes": list(scenes), **extra}


def scene(
    name: str, frames: list[Any], checks: list[Any] | None = None, error: str = ""
) -> dict[str, Any]:
    return {
        "scene": name,
        "script": f"scenes/{name}.py",
        "error": error,
        "frames": frames,
        "checks": checks or [],
    }


def view(*files: ResultsFile) -> Report:
    return build_view(files, link=lambda p: p.name, picture=lambda name, pixels: name)


def results(folder: str, doc: dict[str, Any]) -> ResultsFile:
    return ResultsFile(path=Path(folder) / "results.json", document=doc)


def test_a_flaky_frame_is_a_problem_shown_beside_the_failures() -> None:
    doc = document(scene("a", [frame("a", "f1", "pass"), frame("a", "f2", "flaky")]))
    report = view(results("out", doc))
    assert [(c.status, c.problem) for c in report.cards] == [("flaky", True), ("pass", False)]


def test_failures_come_first_then_errors_missing_measured_and_passes_last() -> None:
    doc = document(
        scene(
            "a",
            [frame("a", "f1", "pass"), frame("a", "f2", "missing"), frame("a", "f3", "fail")],
            [check("a", "f1:q", "measure", "measured"), check("a", "f1:e", "agree", "fail")],
        ),
        scene("broken", [], error="broken.py:1: does not parse"),
        scene("b", [frame("b", "f1", "error"), frame("b", "f2", "pass")]),
    )
    report = view(results("out", doc))
    assert [(c.status, c.scene, c.name) for c in report.cards] == [
        ("fail", "a", "f3"),
        ("fail", "a", "f1:e agree f1:matrix"),
        ("error", "broken", "broken"),
        ("error", "b", "f1"),
        ("missing", "a", "f2"),
        ("measured", "a", "f1:q measure f1:matrix"),
        ("pass", "a", "f1"),
        ("pass", "b", "f2"),
    ]
    assert list(dict.fromkeys(c.status for c in report.shown)) == [
        s
        for s in ORDER[:5]
        if s != "flaky"  # none here: see the next test
    ]
    assert len(report.passes) == 2
    assert [c.status for c in report.cards if c.problem] == [
        "fail",
        "fail",
        "error",
        "error",
        "missing",
    ]
    assert report.scenes == ("a", "b", "broken")
    assert dict(report.counts)["5 frames"] == (
        ("fail", 1),
        ("error", 1),
        ("missing", 1),
        ("pass", 2),
    )


def test_several_files_merge_and_a_frame_in_two_of_them_is_a_usage_error() -> None:
    first = results("shard1", document(scene("a", [frame("a", "f1", "fail")])))
    second = results("shard2", document(scene("b", [frame("b", "f1", "pass")])))
    report = view(first, second)
    assert {(c.scene, c.name, c.source) for c in report.cards} == {
        ("a", "f1", "shard1/results.json"),
        ("b", "f1", "shard2/results.json"),
    }
    again = results("shard3", document(scene("a", [frame("a", "f1", "pass")])))
    with pytest.raises(UsageError) as caught:
        view(first, again)
    assert str(caught.value).count("\n") == 0
    assert "a/f1 is in both shard1/results.json and shard3/results.json" in str(caught.value)


def test_a_check_card_says_what_it_expected_and_its_rotation_gap() -> None:
    metrics = dict.fromkeys(("differing_pixels", "coverage_mismatch", "max_color_error"), 0)
    record = check("a", "f:q", "differ", "fail", metrics={**metrics, "max_depth_error": 0.0})
    card = view(results("out", document(scene("a", [], [record])))).cards[0]
    assert (card.kind, card.expect, card.rotation_gap) == ("check", "differ", "0.5000°")
    assert not card.accept_command  # a check is never accepted


def test_passes_carry_no_images_and_no_command() -> None:
    record = frame("a", "f1", "pass", evidence={"golden": "g.png", "actual": "a.png", "diff": None})
    card = view(results("out", document(scene("a", [record])))).cards[0]
    assert card.images.width == 0
    assert not card.images.actual
    assert not card.accept_command


def test_a_real_failure_has_images_clusters_depth_and_a_crop(tmp_path: Path) -> None:
    project = failing_run(tmp_path / "run")
    results = read_results(project.out)
    report = view(results)
    card = next(c for c in report.cards if c.name == "a040")
    record = next(
        f for s in results.document["scenes"] for f in s["frames"] if f["frame"] == "a040"
    )
    images = card.images
    assert (images.width, images.height, images.zoom) == (64, 64, 4)
    assert images.expected == "a040.expected.png"
    assert images.actual == "a040.actual.png"
    assert images.diff == "a040.diff.png"
    assert images.depth == "tiny/a040.depth-difference.png"
    # from the tolerance to the largest difference, which check measured too
    assert images.depth_scale == f"0.0001 … {record['metrics']['max_depth_error']:.3g}"
    assert images.boxes
    assert images.crop is not None
    largest = images.boxes[0]
    assert largest.pixels == max(b.pixels for b in images.boxes)
    assert images.crop.top <= largest.top
    assert images.crop.left <= largest.left
    assert (images.crop.width, images.crop.height, images.crop.scale) == (48, 48, 3)
    assert images.focus == ((largest.left + largest.right) / 2, (largest.top + largest.bottom) / 2)
    assert shlex.split(card.accept_command) == [
        *("harness", "accept", "--from", str(project.out), "tiny/a040"),
        *("--scenes", str(project.scenes), "--golden", str(project.golden)),
    ]
    assert card.explanation is not None
    assert card.explanation.text.startswith("inputs changed: axis_angle.angle_deg 40 → 41")
    assert card.explanation.inputs == (
        InputChange(path="axis_angle.angle_deg", recorded="40", current="41"),
    )
    moved = next(c for c in report.cards if c.name == "a090").explanation
    assert moved is not None
    assert [(i.path, i.recorded, i.current) for i in moved.inputs] == [("pivot.z", "0.1", "0.16")]
    check_card = next(c for c in report.cards if c.kind == "check" and c.status == "fail")
    assert check_card.images.both
    assert check_card.images.first == "a:quaternion"
    assert not check_card.accept_command


def test_evidence_is_found_in_a_moved_artifact(tmp_path: Path) -> None:
    project = failing_run(tmp_path / "run")
    moved = tmp_path / "downloaded"
    shutil.copytree(project.out, moved)
    shutil.rmtree(project.out)
    shutil.rmtree(project.golden)  # the golden itself is gone too: its copy in the artifact is used
    card = next(c for c in view(read_results(moved)).cards if c.name == "a040")
    assert card.images.both
    assert card.images.boxes
    # the artifact keeps the golden's depth too, so the depth-difference view is there
    assert card.images.depth == "tiny/a040.depth-difference.png"


def test_a_measured_check_shows_both_images_and_explains_nothing(tmp_path: Path) -> None:

    paths = {}
    for kind, value in (("golden", 0), ("actual", 200), ("diff", 90)):
        paths[kind] = tmp_path / "a" / f"f.q__vs__f.m.{kind}.png"
        write_rgb(paths[kind], np.full((4, 6, 3), value, dtype=np.uint8))
    evidence = {kind: str(path) for kind, path in paths.items()}
    record = check("a", "f:q", "measure", "measured", evidence=evidence)
    card = view(ResultsFile(path=tmp_path / "results.json", document=document(
        scene("a", [], [record])))).cards[0]  # fmt: skip
    assert (card.images.width, card.images.height) == (6, 4)
    assert card.images.both
    assert card.images.boxes == ()  # measuring is not failing: nothing to explain
    assert not card.images.depth


def pose(angle: float, offset: list[float] | None, **extra: Any) -> dict[str, Any]:
    """An ``explanation`` told as a rotation, as results.json records it."""
    told = {"angle_deg": angle, "axis": [0.0, 1.0, 0.0], "centre_offset": offset}
    return {"text": "told", "pose": {**told, "offset_bound": 0.0, **extra}}


def test_each_scene_told_as_a_rotation_gets_a_plot_in_frame_order() -> None:
    doc = document(
        scene(
            "seq",
            [
                frame("seq", "f0", "pass"),
                frame("seq", "f1", "fail", explanation=pose(15.0, [0.0, 0.0, 0.01])),
                frame("seq", "f2", "fail", explanation={"text": "no pose"}),
                frame("seq", "f3", "fail", explanation=pose(5.0, None, matches_frame="seq/f0")),
            ],
        ),
        scene("plain", [frame("plain", "g", "fail", explanation={"text": "no pose"})]),
    )
    report = view(results("out", doc))
    (plot,) = report.plots  # none for a scene no failure of which was told as a rotation
    assert plot.scene == "seq"
    angle, centre = plot.panels
    ids = [f"#r-frame--seq--f{i}" for i in range(4)]
    assert [p.href for p in angle.points] == ids == [p.href for p in centre.points]
    assert [p.told for p in angle.points] == [True, True, False, True]
    assert [p.told for p in centre.points] == [True, True, False, False]  # f3: not compared
    assert angle.points[0].y == angle.baseline  # a pass at zero
    assert angle.points[1].y == angle.top  # the largest turn at the top
    assert angle.points[3].y == pytest.approx(
        angle.baseline - (angle.baseline - angle.top) / 3, abs=0.01
    )
    assert angle.largest == "15°"
    assert angle.path.count("M") == 2  # the line breaks at f2, which has no figure
    assert [p.x for p in angle.points] == sorted(p.x for p in angle.points)
    assert "turned 15°" in angle.points[1].title
    card = next(c for c in report.cards if c.name == "f3")
    assert card.explanation is not None
    assert card.explanation.pose is not None
    assert card.explanation.pose.matches_id == "r-frame--seq--f0"  # links to f0's card
    assert card.explanation.pose.centre_offset == ""


def test_a_two_face_bound_is_drawn_as_a_bar() -> None:
    told = pose(1.0, [0.0, -0.001, 0.003], offset_bound=0.0064)
    report = view(results("out", document(scene("t", [frame("t", "f", "fail", explanation=told)]))))
    (plot,) = report.plots
    point = plot.panels[1].points[0]
    assert point.low == plot.panels[1].baseline  # |offset| − bound < 0: the bar starts at zero
    assert point.high == plot.panels[1].top
    assert "± 0.0064" in point.title


@pytest.mark.parametrize(
    ("box", "size", "expected"),
    [
        # a sliver 15 × 123 px widens to 48 px about its middle; its length keeps the margin
        ((100, 50, 223, 65), (256, 256), (98, 33, 127, 48)),
        # at the image's edge the crop moves inside the image
        ((0, 250, 5, 256), (256, 256), (0, 208, 48, 48)),
        ((60, 2, 64, 4), (64, 64), (16, 0, 48, 48)),
        # an image smaller than the minimum is shown whole
        ((10, 10, 12, 12), (20, 30), (0, 0, 30, 20)),
    ],
)
def test_a_crop_shows_at_least_48_pixels_round_its_cluster(
    box: tuple[int, int, int, int], size: tuple[int, int], expected: tuple[int, int, int, int]
) -> None:
    top, left, bottom, right = box
    cluster = Cluster(top=top, left=left, bottom=bottom, right=right, pixels=1)
    crop = _crop(cluster, *size)
    assert (crop.top, crop.left, crop.height, crop.width) == expected
    assert crop.top <= cluster.top
    assert crop.top + crop.height >= cluster.bottom
    assert crop.left <= cluster.left
    assert crop.left + crop.width >= cluster.right

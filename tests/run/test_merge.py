"""``harness merge``: shards of a check become the run one check would have made."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from harness.cli import main
from tests.conftest import Project, comparable


@pytest.fixture
def failing(project: Project) -> Project:
    """Two scenes with goldens; one frame of each no longer matches, one is missing."""
    project.write_scene("alpha", [0, 30, 60, 90])
    project.write_scene("beta", [10, 20, 30])
    project.write_script("broken", "raise RuntimeError('no')\n")
    assert main(["update", "alpha", "beta", *project.args()]) == 0
    project.write_scene("alpha", [0, 31, 60, 90, 120])
    for suffix in (".png", ".depth.exr"):
        shutil.copy(
            project.golden / "beta" / f"a010{suffix}", project.golden / "beta" / f"a020{suffix}"
        )
    return project


def check(project: Project, out: str, *extra: str) -> int:
    return main(["check", *project.args("--out", str(project.root / out), *extra)])


def results(folder: Path) -> dict[str, object]:
    document: dict[str, object] = json.loads((folder / "results.json").read_text())
    return document


def test_merged_shards_are_the_unsharded_run(
    failing: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    root = failing.root
    assert check(failing, "whole") == 1
    assert check(failing, "one", "--shard", "1/2") == 1
    check(failing, "two", "--shard", "2/2", "-j", "2")
    capsys.readouterr()
    status = main(["merge", str(root / "one"), str(root / "two"), "--out", str(root / "whole2")])
    assert status == 1
    merged = results(root / "whole2")
    shards = merged.pop("shards")
    assert [s["shard"] for s in shards] == ["1/2", "2/2"]  # type: ignore[attr-defined]
    expected = json.loads(
        (root / "whole" / "results.json")
        .read_text()
        .replace(str(root / "whole"), str(root / "whole2"))
    )
    assert comparable(merged) == comparable(expected)
    assert "merge: 8 frames: 5 passed, 1 failed, 2 missing, 0 errors" in capsys.readouterr().out
    for scene in merged["scenes"]:  # type: ignore[attr-defined]
        for frame in scene["frames"]:
            for path in frame["evidence"].values():
                assert not isinstance(path, str) or Path(path).is_file(), path


def test_the_merged_step_summary_is_the_unsharded_runs_and_annotates_nothing_again(
    failing: Project, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    root = failing.root
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    summaries, annotations = {}, {}
    for out, extra in (("whole", ()), ("one", ("--shard", "1/2")), ("two", ("--shard", "2/2"))):
        summaries[out] = root / f"{out}.md"
        monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summaries[out]))
        check(failing, out, *extra)
        printed = capsys.readouterr().out.splitlines()
        annotations[out] = sorted(line for line in printed if line.startswith("::error"))
    assert len(annotations["whole"]) == 4  # a changed frame, two missing, a failing script
    assert sorted(annotations["one"] + annotations["two"]) == annotations["whole"]
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(root / "merged.md"))
    main(["merge", str(root / "one"), str(root / "two"), "--out", str(root / "whole2")])
    assert "::error" not in capsys.readouterr().out  # the shards' checks annotated
    heading, rest = (root / "merged.md").read_text().split("\n", 1)
    assert heading == "## harness check, merged from 2 shards"
    whole = summaries["whole"].read_text().replace(str(root / "whole"), str(root / "whole2"))
    assert whole == f"## harness check\n{rest}"
    assert "harness accept --from" in rest
    for shard in ("one", "two"):
        assert summaries[shard].read_text() != summaries["whole"].read_text()


def test_shards_checked_against_different_goldens_are_refused(
    failing: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    root = failing.root
    check(failing, "one", "--shard", "1/2")
    manifest = failing.golden / "beta" / "manifest.json"
    manifest.write_text(json.dumps(json.loads(manifest.read_text()), indent=1))
    check(failing, "two", "--shard", "2/2")
    capsys.readouterr()
    status = main(["merge", str(root / "one"), str(root / "two"), "--out", str(root / "m")])
    assert status == 2
    assert "were checked against different goldens" in capsys.readouterr().err
    assert not (root / "m").exists()


def test_overlapping_or_missing_shards_are_refused(
    failing: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    root = failing.root
    check(failing, "one", "--shard", "1/2")
    shutil.copytree(root / "one", root / "again")
    capsys.readouterr()
    assert main(["merge", str(root / "one"), "--out", str(root / "m")]) == 2
    assert "missing work: " in capsys.readouterr().err
    assert main(["merge", str(root / "one"), str(root / "again"), "--out", str(root / "m")]) == 2
    assert "both checked" in capsys.readouterr().err
    assert main(["merge", str(root / "nothing"), "--out", str(root / "m")]) == 2
    assert "results.json: not found" in capsys.readouterr().err


def _two_shards(project: Project) -> tuple[Path, Path, Path]:
    """A check in two shards, and a merge folder holding a file of its own."""
    root = project.root
    check(project, "one", "--shard", "1/2")
    check(project, "two", "--shard", "2/2")
    (root / "m").mkdir()
    (root / "m" / "kept.txt").write_text("mine")
    return root / "one", root / "two", root / "m"


def _refused(folders: tuple[Path, Path, Path], capsys: pytest.CaptureFixture[str]) -> str:
    """merge of the two shards: refused (exit 2), the merge folder untouched; its line."""
    one, two, merged = folders
    capsys.readouterr()
    assert main(["merge", str(one), str(two), "--out", str(merged)]) == 2
    assert [p.name for p in merged.iterdir()] == ["kept.txt"]
    return capsys.readouterr().err


def test_a_shard_whose_results_are_out_of_shape_is_refused_naming_it(
    failing: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    folders = _two_shards(failing)
    path = folders[0] / "results.json"
    document: Any = results(folders[0])
    index = next(i for i, scene in enumerate(document["scenes"]) if scene["frames"])
    del document["scenes"][index]["frames"][0]["evidence"]
    path.write_text(json.dumps(document))
    assert _refused(folders, capsys) == (
        f"harness merge: {path}: not a results file this harness can read "
        f"(scenes[{index}].frames[0].evidence: missing)\n"
    )


def test_a_shard_that_judged_a_frame_outside_its_units_is_refused(
    failing: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    folders = _two_shards(failing)
    one, two = results(folders[0]), results(folders[1])
    path = folders[1] / "results.json"
    theirs: Any = one
    scene = next(s for s in theirs["scenes"] if s["frames"])
    ours: Any = two
    same = next(s for s in ours["scenes"] if s["scene"] == scene["scene"])
    planned = scene["frames"][0]["frame"]  # in the plan, but one shard's
    for change, named in (("frame", planned), ("frame", "stray"), ("check", planned)):
        document = json.loads(json.dumps(ours))
        target = next(s for s in document["scenes"] if s["scene"] == scene["scene"])
        if change == "frame":
            target["frames"] = [{**scene["frames"][0], "frame": named}]
        else:
            target["checks"] = [{**scene["checks"][0], "second": f"{named}:matrix"}]
            target["checks"][0]["first"] = f"{same['frames'][0]['frame']}:quaternion"
        path.write_text(json.dumps(document))
        assert _refused(folders, capsys) == (
            f"harness merge: {folders[1]} (shard 2/2): {scene['scene']}/{named} is in none "
            "of the units it ran\n"
        )


def problems_printed(out: str, summary: str) -> list[str]:
    """The failing frames, checks and scene errors a run printed before its summary line,
    each a headline and its details (its notes left out)."""
    lines = out.splitlines()
    end = next(i for i, line in enumerate(lines) if line.startswith(summary))
    kept, keep = [], False
    for line in lines[:end]:
        if not line.startswith(" "):
            keep = line.split(" ")[0] in ("FAIL", "FLAKY", "MISSING", "ERROR")
        if keep:
            kept.append(line)
    return kept


def test_merge_names_the_failing_frames_as_the_unsharded_check_does(
    failing: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    root = failing.root
    capsys.readouterr()
    check(failing, "whole")
    whole = problems_printed(capsys.readouterr().out, "check: ")
    check(failing, "one", "--shard", "1/2")
    check(failing, "two", "--shard", "2/2")
    capsys.readouterr()
    main(["merge", str(root / "one"), str(root / "two"), "--out", str(root / "whole2")])
    merged = problems_printed(capsys.readouterr().out, "merge: ")
    assert merged == [line.replace(str(root / "whole"), str(root / "whole2")) for line in whole]
    headlines = [line for line in merged if not line.startswith(" ")]
    assert headlines[1:] == ["MISSING alpha/a031", "MISSING alpha/a120", "FAIL    beta/a020"]
    assert headlines[0].startswith("ERROR   broken: ")
    accept = f"accept with: harness accept --from {root / 'whole2'} beta/a020"
    assert any(line.strip().startswith(accept) for line in merged)

"""Goldens no frame claims: reported by ``check`` with the command that removes them, counted,
failing the run unless allowed, and never judged by a run that did not cover them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from harness.cli import main
from tests.conftest import Project


def made(project: Project) -> Project:
    """Two scenes with goldens; then ``tiny`` drops a090 and a stray PNG is put beside it,
    ``gone``'s script is deleted, and a variant folder is left of a scene no script declares."""
    project.write_scene("tiny", [0, 40, 90])
    project.write_scene("other", [0, 40])
    assert main(["update", *project.args()]) == 0
    project.write_scene("tiny", [0, 40])
    shutil.copy(project.golden / "tiny" / "a000.png", project.golden / "tiny" / "stray.png")
    project.write_scene("gone", [0])
    assert main(["update", "gone", *project.args()]) == 0
    (project.scenes / "gone.py").unlink()
    shutil.copytree(project.golden / "other", project.golden / "@egl" / "ghost")
    return project


def check(capsys: pytest.CaptureFixture[str], project: Project, *extra: str) -> tuple[int, str]:
    capsys.readouterr()
    status = main(["check", *extra, *project.args("--out", str(project.out))])
    return status, capsys.readouterr().out


def orphans(project: Project, out: Path | None = None) -> list[tuple[str, str]]:
    document = json.loads(((out or project.out) / "results.json").read_text())
    return [(o["kind"], Path(o["path"]).name) for o in document["orphans"]]


EVERY = [
    ("frame", "a090.png"),
    ("frame", "stray.png"),
    ("scene", "gone"),
    ("variant", "ghost"),
]


def test_check_notes_each_orphan_with_its_removal_and_fails(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    status, out = check(capsys, project)
    assert status == 1
    notes = [line for line in out.splitlines() if line.startswith("NOTE    orphan: ")]
    assert len(notes) == 4
    tiny = project.golden / "tiny"
    assert notes[0] == (
        f"NOTE    orphan: {tiny / 'a090.png'}: tiny declares no such frame; remove it with: "
        f"harness update tiny {' '.join(project.args())}"
    )
    assert notes[1].endswith(f"remove it with: rm {tiny / 'stray.png'}")
    assert notes[3].endswith(f"remove it with: rm -r {project.golden / '@egl' / 'ghost'}")
    assert "; 4 orphaned goldens" in out
    assert orphans(project) == EVERY
    assert "4 orphaned goldens: no frame claims them" in (project.out / "index.html").read_text()


def test_the_removal_commands_remove_them(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    check(capsys, project)
    document = json.loads((project.out / "results.json").read_text())
    for orphan in document["orphans"]:
        words = orphan["remove"].split()
        if words[:2] == ["rm", "-r"]:
            shutil.rmtree(words[2])
        elif words[0] == "rm":
            for name in words[1:]:
                Path(name).unlink()
        else:
            assert words[0] == "harness"
            assert main(words[1:]) == 0
    status, out = check(capsys, project)
    assert status == 0, out
    assert orphans(project) == []


def test_allow_orphans_notes_them_and_fails_nothing(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    status, out = check(capsys, project, "--allow-orphans")
    assert status == 0
    assert "; 4 orphaned goldens" in out
    assert orphans(project) == EVERY


def test_two_workers_find_what_one_process_finds(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    assert check(capsys, project, "-j", "2")[0] == 1
    assert orphans(project) == EVERY


def test_a_check_of_one_scene_judges_that_scene_only(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    assert check(capsys, project, "tiny")[0] == 1
    assert orphans(project) == EVERY[:2]
    status, out = check(capsys, project, "other")
    assert status == 0, out
    assert orphans(project) == []


def test_shards_report_their_units_and_the_merge_the_whole_suites(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    found = []
    for index in (1, 2):
        out = project.root / f"out-{index}"
        main(["check", "--shard", f"{index}/2", *project.args("--out", str(out))])
        found += orphans(project, out)
    assert sorted(found) == sorted(EVERY)  # each orphan in exactly one shard
    capsys.readouterr()
    status = main(["merge", str(project.root / "out-1"), str(project.root / "out-2"),
                   "--out", str(project.root / "merged")])  # fmt: skip
    assert status == 1
    assert orphans(project, project.root / "merged") == EVERY
    assert "; 4 orphaned goldens" in capsys.readouterr().out


def test_a_script_that_fails_to_load_keeps_its_goldens_from_being_orphans(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    made(project)
    (project.scenes / "tiny.py").write_text("raise RuntimeError('broken today')\n")
    status, _ = check(capsys, project)
    assert status == 1  # the script's error
    assert ("frame", "a090.png") not in orphans(project)
    assert ("scene", "tiny") not in [(kind, name) for kind, name in orphans(project)]

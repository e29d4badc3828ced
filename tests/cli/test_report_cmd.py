"""``harness report``, and the report every ``harness check`` writes, driven through ``main``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.cli import main
from tests.conftest import Project


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_check_writes_the_report_and_names_it_after_the_results(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40])
    assert main(["update", *project.args()]) == 0
    capsys.readouterr()
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.out)))
    assert status == 0
    lines = out.splitlines()
    assert lines[-2:] == [
        f"results: {project.out / 'results.json'}",
        f"report: {project.out / 'index.html'}",
    ]
    html = (project.out / "index.html").read_text()
    summary = json.loads((project.out / "results.json").read_text())["summary"]
    passed = summary["frames"]["pass"] + summary["checks"]["pass"]
    assert f"{passed} passed</summary>" in html
    assert passed == 2 + 6
    assert "<img" not in html  # passes cost no images
    assert not (project.out / "report-files").exists()


def test_report_merges_several_results_files(
    capsys: pytest.CaptureFixture[str], project: Project, tmp_path: Path
) -> None:
    project.write_scene("one", [0])
    project.write_scene("two", [0, 40])
    assert main(["update", *project.args()]) == 0
    for name in ("one", "two"):
        assert main(["check", name, *project.args("--out", str(tmp_path / name))]) == 0
    capsys.readouterr()
    status, out, err = run(
        capsys, "report", str(tmp_path / "one"), str(tmp_path / "two" / "results.json"),
        "--out", str(tmp_path / "merged"),
    )  # fmt: skip
    assert (status, err) == (0, "")
    assert out == f"report: {tmp_path / 'merged' / 'index.html'}\n"
    html = (tmp_path / "merged" / "index.html").read_text()
    for name in ("one/a000", "two/a000", "two/a040"):
        assert f'data-name="{name}"' in html


def test_the_same_frame_in_two_inputs_is_one_usage_line(
    capsys: pytest.CaptureFixture[str], project: Project, tmp_path: Path
) -> None:
    project.write_scene("tiny", [0])
    assert main(["update", *project.args()]) == 0
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    copy = tmp_path / "copy.json"
    copy.write_text((project.out / "results.json").read_text())
    capsys.readouterr()
    status, out, err = run(
        capsys, "report", str(project.out), str(copy), "--out", str(tmp_path / "r")
    )
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith("harness report: tiny/a000 is in both ")
    assert str(copy) in err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (None, "no such results file"),
        ("{not json", "not a results file (not JSON: Expecting property name"),
        (
            json.dumps({"schema": 1}),
            "not a results file this harness can read (command: missing)",
        ),
        (
            json.dumps({"schema": 1, "command": "check", "exit_code": 0, "provenance": None}),
            "not a results file this harness can read (scenes: missing)",
        ),
        (json.dumps({"schema": 99, "scenes": []}), "results schema 99 is not supported"),
    ],
)
def test_a_bad_input_is_one_line_naming_the_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, content: str | None, expected: str
) -> None:
    path = tmp_path / "results.json"
    if content is not None:
        path.write_text(content)
    status, _, err = run(capsys, "report", str(path), "--out", str(tmp_path / "r"))
    assert status == 2
    assert err == f"harness report: {path}: {expected}" + err.split(expected, 1)[1]
    assert err.count("\n") == 1
    assert "Traceback" not in err


def test_report_requires_an_out_folder(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    status, _, err = run(capsys, "report", str(tmp_path))
    assert status == 2
    assert "--out" in err

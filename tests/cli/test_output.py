"""What check prints for people and CI: progress, quiet/verbose, JUnit XML, GitHub output."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from harness.cli import main
from tests.conftest import Project


@pytest.fixture
def regressed(project: Project) -> Project:
    """tiny: a040 renders 41° against its golden; a120 has no golden."""
    project.write_scene("tiny", [0, 40, 90])
    project.copy_scene("slerp")  # has measured checks
    assert main(["update", "tiny", *project.args()]) == 0
    source = project.scenes / "tiny.py"
    source.write_text(
        source.read_text()
        .replace("angle=angle", "angle=angle + (1 if angle == 40 else 0)")
        .replace("[0, 40, 90]", "[0, 40, 90, 120]")
    )
    return project


def check(project: Project, capsys: pytest.CaptureFixture[str], *extra: str) -> tuple[str, str]:
    assert main(["check", *project.args("--out", str(project.out), *extra)]) == 1
    captured = capsys.readouterr()
    return captured.out, captured.err


def test_off_a_terminal_each_scene_is_a_line_as_it_finishes(
    regressed: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    out, err = check(regressed, capsys)
    assert err == ""
    assert out.splitlines()[:2] == [
        "slerp: pass, 9 frames, 36 checks",
        "tiny: fail, 4 frames (2 not passing), 12 checks",
    ]


def test_measured_checks_are_a_table_only_with_verbose(
    regressed: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    out, _ = check(regressed, capsys)
    assert "MEASURED" not in out
    assert "20 measured checks (not judged): shown with --verbose" in out
    out, _ = check(regressed, capsys, "--verbose")
    table = out[out.index("measured ") :].splitlines()[:21]
    assert table[0].split() == ["measured", "gap°", "differ%", "ssim"]
    assert all(line.startswith("slerp: ") for line in table[1:])


def test_quiet_prints_only_failures_and_the_summary(
    regressed: Project, capsys: pytest.CaptureFixture[str]
) -> None:
    out, err = check(regressed, capsys, "--quiet")
    assert err == ""
    assert "slerp: pass" not in out
    headlines = [line for line in out.splitlines() if not line.startswith(" ")]
    assert headlines[:2] == ["FAIL    tiny/a040", "MISSING tiny/a120"]
    assert headlines[2].startswith("check: 13 frames: 11 passed, 1 failed, 1 missing")
    assert headlines[3].startswith("results: ")


def test_junit_xml_from_the_cli_has_metrics_and_attachments(
    regressed: Project, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    check(regressed, capsys, "--junit", str(tmp_path / "junit.xml"))
    suite = ET.parse(tmp_path / "junit.xml").getroot().find("testsuite")
    assert suite is not None
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == (
        "61",
        "2",
        "0",
    )  # 9 + 4 frames, 36 + 12 checks
    case = suite.find("testcase[@name='a040']")
    assert case is not None
    assert case.get("classname") == "tiny"
    properties = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert properties["status"] == "fail"
    assert int(properties["differing_pixels"] or 0) > 0
    failure = case.find("failure")
    assert failure is not None
    assert "pixels differ" in (failure.get("message") or "")
    out = case.findtext("system-out") or ""
    assert f"[[ATTACHMENT|{(regressed.out / 'tiny' / 'a040.diff.png').resolve()}]]" in out


def test_in_github_actions_a_summary_and_annotations_are_written(
    regressed: Project, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    summary = regressed.root / "summary.md"
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    out, _ = check(regressed, capsys)
    script = regressed.scenes / "tiny.py"
    scene_line = 1 + script.read_text().splitlines().index("SCENE = Scene(")
    annotations = [line for line in out.splitlines() if line.startswith("::error ")]
    where = f"file={str(script).replace(':', '%3A')},line={scene_line}"
    assert annotations[0].startswith(f"::error {where},title=harness: tiny/a040::FAIL tiny/a040: ")
    assert len(annotations) == 2
    text = summary.read_text()
    assert "| frames | 11 | 1 | 0 | 1 | 0 | |" in text
    accept = (  # accept audits what it promotes: it names the scenes too
        f"harness accept --from {regressed.out} tiny/a040 "
        f"--scenes {regressed.scenes} --golden {regressed.golden}"
    )
    assert f"`{accept}`" in text
    assert "| fail | `tiny/a040` | differing=" in text
    monkeypatch.delenv("GITHUB_ACTIONS")
    monkeypatch.delenv("GITHUB_STEP_SUMMARY")
    out, _ = check(regressed, capsys)
    assert "::error" not in out
    assert summary.read_text() == text

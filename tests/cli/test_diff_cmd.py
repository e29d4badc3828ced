"""``harness diff``: idiff's verdicts, with thresholds in check's unit (levels of 255)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.cli import main
from harness.exit_codes import EXIT_FAILED, EXIT_OK, EXIT_UNUSABLE
from harness.files.image_files import read_png, write_png

GOLDEN = Path(__file__).resolve().parents[2] / "golden" / "spin"


def run(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.fixture
def pair(tmp_path: Path) -> tuple[Path, Path]:
    """A 10×10 black image, and a copy of it in which 4 pixels are 3 levels off in one
    channel and 1 pixel is 10 levels off in all three: 5% and 1% of the pixels."""
    a = np.zeros((10, 10, 3), np.uint8)
    b = a.copy()
    b[0, :4, 1] = 3
    b[9, 9] = 10
    write_png(tmp_path / "a.png", a)
    write_png(tmp_path / "b.png", b)
    return tmp_path / "a.png", tmp_path / "b.png"


def test_identical_files_pass_and_every_line_is_printed_once(
    capsys: pytest.CaptureFixture[str],
) -> None:
    golden = GOLDEN / "inside_030.png"
    status, out, _ = run(capsys, "diff", golden, golden)
    assert status == EXIT_OK
    lines = out.splitlines()
    assert lines[-1] == "PASS"
    assert "  0 pixels (0%) over 0 levels (--warn, --fail)" in lines
    assert "  Max error = 0 levels" in lines
    assert len(lines) == len(set(lines))


def test_thresholds_count_levels_of_255_exactly(
    capsys: pytest.CaptureFixture[str], pair: tuple[Path, Path]
) -> None:
    """A channel 3 levels off is over --fail 2 and not over --fail 3, as check counts it."""
    _, out, _ = run(capsys, "diff", *pair, "--warn", "2", "--fail", "3")
    assert "  5 pixels (5%) over 2 levels (--warn)" in out
    assert "  1 pixels (1%) over 3 levels (--fail)" in out
    assert "  Max error = 10 levels @ (9, 9)" in out
    _, out, _ = run(capsys, "diff", *pair, "--warn", "9.9", "--fail", "10")
    assert "  1 pixels (1%) over 9.9 levels (--warn)" in out
    assert "  0 pixels (0%) over 10 levels (--fail)" in out


@pytest.mark.parametrize(
    ("options", "verdict", "status"),
    [
        ([], "FAILURE", EXIT_FAILED),  # any difference fails by default, as in idiff
        (["--fail", "10"], "WARNING", EXIT_OK),  # under --fail, over --warn (0)
        (["--fail", "10", "--warn", "10"], "PASS", EXIT_OK),
        (["--fail", "3", "--warn", "10"], "FAILURE", EXIT_FAILED),  # the 10-level pixel
        (["--fail", "3", "--failpercent", "1"], "WARNING", EXIT_OK),  # 1% may fail
        (["--fail", "2", "--failpercent", "1"], "FAILURE", EXIT_FAILED),  # 5% fail
        (["--fail", "10", "--warnpercent", "5"], "PASS", EXIT_OK),  # 5% may warn
        (["--fail", "10", "--warnpercent", "4.9"], "WARNING", EXIT_OK),
    ],
)
def test_verdict_and_exit_status_follow_idiff_rules(
    capsys: pytest.CaptureFixture[str],
    pair: tuple[Path, Path],
    options: list[str],
    verdict: str,
    status: int,
) -> None:
    code, out, _ = run(capsys, "diff", *pair, *options)
    assert out.splitlines()[-1] == verdict
    assert code == status


def test_different_files_fail_and_write_a_diff_image(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    output = tmp_path / "d.png"
    a, b = GOLDEN / "inside_030.png", GOLDEN / "inside_045.png"
    status, out, _ = run(capsys, "diff", a, b, "-o", output)
    assert status == EXIT_FAILED
    assert out.splitlines()[-1] == "FAILURE"
    assert f"  diff image: {output}" in out
    diff = read_png(output)
    assert diff.max() > 0
    assert run(capsys, "diff", a, b, "--fail", "255")[0] == EXIT_OK


def test_unreadable_file_exits_2_naming_it(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not a png")
    status, _, err = run(capsys, "diff", junk, junk)
    assert status == EXIT_UNUSABLE
    assert str(junk) in err
    status, _, err = run(capsys, "diff", tmp_path / "none.png", junk)
    assert status == EXIT_UNUSABLE
    assert f"{tmp_path / 'none.png'}: no such file" in err


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--fail", "256", "--fail 256: expected 0-255"),
        ("--warn", "-1", "--warn -1: expected 0-255"),
        ("--failpercent", "101", "--failpercent 101: expected 0-100"),
        ("--warnpercent", "-0.5", "--warnpercent -0.5: expected 0-100"),
    ],
)
def test_out_of_range_threshold_exits_2_naming_the_option(
    capsys: pytest.CaptureFixture[str],
    pair: tuple[Path, Path],
    option: str,
    value: str,
    message: str,
) -> None:
    status, out, err = run(capsys, "diff", *pair, f"{option}={value}")
    assert status == EXIT_UNUSABLE
    assert err == f"harness diff: {message}\n"
    assert out == ""


def test_different_sizes_fail(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    write_png(tmp_path / "a.png", np.zeros((8, 8, 3), np.uint8))
    write_png(tmp_path / "b.png", np.zeros((8, 9, 3), np.uint8))
    status, out, _ = run(capsys, "diff", tmp_path / "a.png", tmp_path / "b.png")
    assert status == EXIT_FAILED
    assert f"{tmp_path / 'a.png'} is 8x8x3, {tmp_path / 'b.png'} is 9x8x3" in out
    assert out.splitlines()[-1] == "FAILURE"


def test_help_states_the_unit(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["diff", "--help"]) == EXIT_OK
    text = " ".join(capsys.readouterr().out.split())
    assert "--fail LEVELS a pixel fails when a channel differs by more than LEVELS of 255" in text

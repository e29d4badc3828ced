"""harness.run.accept and ``harness accept --from``: promoting the renders a check kept.

Every refusal is one line and writes nothing; an accepted run makes the
next ``check`` pass.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from harness.cli import main
from harness.files.image_files import read_exr, read_png, write_png
from harness.render.image import RenderedImage
from tests.conftest import Project


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def regressed(project: Project, capsys: pytest.CaptureFixture[str]) -> None:
    """Goldens for angles 0, 40, 90; then the scene turns 41° where a040 holds 40°, and
    a new frame a120 has no golden; ``check`` keeps both renders in ``project.out``."""
    project.write_scene("tiny", [0, 40, 90])
    assert main(["update", *project.args()]) == 0
    source = project.scenes / "tiny.py"
    source.write_text(
        source.read_text()
        .replace("angle=angle", "angle=angle + (1 if angle == 40 else 0)")
        .replace("[0, 40, 90]", "[0, 40, 90, 120]")
    )
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    capsys.readouterr()


def accept(*extra: str, project: Project) -> list[str]:
    return ["accept", "--from", str(project.out), *extra, *project.args()]


def test_check_keeps_the_render_and_records_its_hashes(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    results = json.loads((project.out / "results.json").read_text())
    frames = {f["frame"]: f for f in results["scenes"][0]["frames"]}
    for name in ("a040", "a120"):
        evidence = frames[name]["evidence"]
        png, exr = (
            project.out / "tiny" / f"{name}.actual.png",
            project.out / "tiny" / (f"{name}.actual.depth.exr"),
        )
        assert evidence["actual_depth"] == str(exr)
        hashes = evidence["actual_hashes"]
        assert hashes["png_sha256"] == hashlib.sha256(png.read_bytes()).hexdigest()
        assert hashes["exr_sha256"] == hashlib.sha256(exr.read_bytes()).hexdigest()
        color = read_png(png)
        image = RenderedImage(color=color, depth=read_exr(exr))
        assert (hashes["color_sha256"], hashes["depth_sha256"]) == (
            image.color_sha256,
            image.depth_sha256,
        )
        assert frames[name]["inputs"]["kind"] == "pose"
    assert frames["a040"]["evidence"]["golden_depth"] == str(project.golden / "tiny/a040.depth.exr")
    assert frames["a000"]["evidence"]["actual"] is None  # a pass keeps nothing


def test_accept_promotes_the_failing_and_missing_frames_and_check_passes(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    untouched = {k: v for k, v in project.snapshot().items() if "a090" in k or "a000" in k}
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 0, out
    lines = out.splitlines()
    assert "ADDED   tiny/a120" in lines
    changed = next(line for line in lines if line.startswith("CHANGED tiny/a040"))
    assert "against the old golden: differing=" in changed
    assert "accept: 1 added, 1 changed, 0 unchanged, 0 removed" in out
    assert {k: v for k, v in project.snapshot().items() if k in untouched} == untouched
    manifest = json.loads((project.golden / "tiny" / "manifest.json").read_text())
    assert sorted(manifest["frames"]) == ["a000", "a040", "a090", "a120"]
    assert manifest["frames"]["a040"]["inputs"]["axis_angle"]["angle_deg"] == 41
    assert main(["check", *project.args("--out", str(project.root / "again"))]) == 0
    capsys.readouterr()


def test_accept_of_one_frame_leaves_the_other(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    status, out, _ = run(capsys, *accept("tiny/a120", project=project))
    assert status == 0
    assert "ADDED   tiny/a120" in out
    assert "tiny/a040" not in out
    status, out, _ = run(capsys, "check", *project.args("--out", str(project.root / "again")))
    assert status == 1
    assert "FAIL    tiny/a040" in out
    assert "a120" not in out


def test_a_tampered_render_is_refused_in_one_line_and_nothing_is_written(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    kept = project.out / "tiny" / "a040.actual.png"
    color = read_png(kept)
    color[0, 0] ^= 1  # one bit of one pixel
    write_png(kept, np.ascontiguousarray(color))
    before = project.snapshot()
    status, out, err = run(capsys, *accept(project=project))
    assert status == 1
    (refusal,) = [line for line in out.splitlines() if line.startswith("REFUSED")]
    assert refusal.startswith(f"REFUSED tiny/a040: {kept}: SHA-256 ")
    assert "that results.json records" in refusal
    assert "accept: nothing written: 1 refused" in out
    assert project.snapshot() == before
    assert "Traceback" not in out + err


def test_pixels_unlike_the_recorded_ones_are_refused_even_if_the_file_hash_is_updated(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    kept = project.out / "tiny" / "a040.actual.png"
    color = read_png(kept)
    color[0, 0] ^= 1
    write_png(kept, np.ascontiguousarray(color))
    results_path = project.out / "results.json"
    results = json.loads(results_path.read_text())
    frame = next(f for f in results["scenes"][0]["frames"] if f["frame"] == "a040")
    frame["evidence"]["actual_hashes"]["png_sha256"] = hashlib.sha256(kept.read_bytes()).hexdigest()
    results_path.write_text(json.dumps(results))
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 1
    assert f"REFUSED tiny/a040: {kept}: pixels are not those results.json records" in out


def test_a_frame_whose_check_failed_in_that_run_is_refused(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    source = """
        from harness.frames import Pose
        from harness.rotations import AxisAngle
        from harness.scene import Scene, agree

        SCENE = Scene(
            name="pair",
            size=(64, 64),
            frames=[Pose(name="a", rotation=AxisAngle(axis=(0, 1, 0), angle=ANGLE)),
                    Pose(name="b", rotation=AxisAngle(axis=(0, 1, 0), angle=30))],
            checks=[CHECKS],
        )
        """
    project.write_script("pair", source.replace("ANGLE", "30").replace("CHECKS", ""))
    assert main(["update", *project.args()]) == 0
    # a now turns further and must agree with b, which it cannot
    project.write_script("pair", source.replace("ANGLE", "35").replace("CHECKS", 'agree("a", "b")'))
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    before = project.snapshot()
    capsys.readouterr()
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 1
    assert "REFUSED pair/a: check a:quaternion agree b:quaternion failed in that run" in out
    assert "it compares pair/b too, which no accept of pair/a changes" in out  # the other
    assert project.snapshot() == before


def test_another_renderers_run_needs_force(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    manifest_path = project.golden / "tiny" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    manifest["provenance"]["gl_renderer"] = "Some Other Renderer"
    manifest_path.write_text(json.dumps(manifest))
    before = project.snapshot()
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 1
    refusal = next(line for line in out.splitlines() if line.startswith("REFUSED tiny:"))
    assert (
        "the run's renderer differs from the goldens': gl_renderer: 'Some Other Renderer' ->"
        in refusal
    )
    assert project.snapshot() == before
    forced = refusal.split("promote anyway with: ")[1]
    assert forced.startswith("harness accept --from ")
    assert forced.endswith(f"--force {' '.join(project.args())}")
    status, out, _ = run(capsys, *accept("--force", project=project))
    assert status == 0
    assert "NOTE    tiny: promoted from another renderer: gl_renderer" in out
    assert main(["check", *project.args("--out", str(project.root / "again"))]) == 0
    capsys.readouterr()


def test_bad_sources_and_selections_are_one_line_usage_errors(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    status, _, err = run(capsys, "accept", "--from", str(project.root / "nowhere"))
    assert status == 2
    assert "no results.json" in err
    regressed(project, capsys)
    status, _, err = run(capsys, *accept("nope", project=project))
    assert status == 2
    assert "no scene 'nope'; it has tiny" in err
    status, _, err = run(capsys, *accept("tiny/a999", project=project))
    assert status == 2
    assert "scene 'tiny' has no frame 'a999'" in err
    results_path = project.out / "results.json"
    results = json.loads(results_path.read_text())
    del results["scenes"][0]["frames"][1]["status"]
    results_path.write_text(json.dumps(results))
    status, _, err = run(capsys, *accept(project=project))
    assert status == 2
    assert err == (
        f"harness accept: {results_path}: not a results file this harness can read "
        "(scenes[0].frames[1].status: missing)\n"
    )
    results_path.write_text("{")
    status, _, err = run(capsys, *accept(project=project))
    assert status == 2
    assert f"{results_path}: not a results file (not JSON: " in err
    assert len(err.strip().splitlines()) == 1


def test_a_name_that_would_leave_golden_is_refused(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    results_path = project.out / "results.json"
    results = json.loads(results_path.read_text())
    results["scenes"][0]["frames"][1]["frame"] = "../../escape"
    results_path.write_text(json.dumps(results))
    before = project.snapshot()
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 1
    assert "REFUSED tiny/../../escape: results.json names frame name '../../escape' is not" in out
    assert project.snapshot() == before
    assert not (project.root / "escape.png").exists()


def test_a_run_that_passed_has_nothing_to_accept(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    assert main(["check", *project.args("--out", str(project.out))]) == 0
    before = project.snapshot()
    capsys.readouterr()
    status, out, _ = run(capsys, *accept("tiny/a040", project=project))
    assert status == 0
    assert "NOTE    tiny/a040: pass in that run; nothing to accept" in out
    assert "nothing to accept" in out.splitlines()[-1]
    assert project.snapshot() == before


def zipped(folder: Path, path: Path) -> Path:
    """``folder``'s contents zipped as ``actions/upload-artifact`` zips them: no folder
    entries, names relative to the folder."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for file in sorted(folder.rglob("*")):
            if file.is_file():
                archive.write(file, file.relative_to(folder).as_posix())
    return path


def test_accept_from_a_ci_artifacts_zip_is_accept_from_its_folder(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    artifact = zipped(project.out, project.root / "harness-out.zip")
    shutil.rmtree(project.out)  # only the zip is left, as after a download
    status, out, _ = run(capsys, "accept", "--from", str(artifact), *project.args())
    assert status == 0, out
    assert "accept: 1 added, 1 changed, 0 unchanged, 0 removed" in out
    assert main(["check", *project.args("--out", str(project.root / "again"))]) == 0
    capsys.readouterr()


def test_a_hostile_zip_is_refused_in_one_line_and_nothing_is_written(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    artifact = zipped(project.out, project.root / "harness-out.zip")
    with zipfile.ZipFile(artifact, "a") as archive:
        archive.writestr("../../golden/tiny/a000.png", b"overwritten")
    before = project.snapshot()
    status, _, err = run(capsys, "accept", "--from", str(artifact), *project.args())
    assert status == 2
    assert err == (
        f"harness accept: {artifact}: member '../../golden/tiny/a000.png' leaves the folder (..)\n"
    )
    assert project.snapshot() == before


CLIPPED = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="tiny",
    size=(64, 64),
    frames=[
        Pose(name="a000", rotation=AxisAngle(axis=(1, 2, 0.5), angle=0), pivot=(0.2, 0.0, 0.1)),
        Pose(name="far", rotation=AxisAngle(axis=(0, 0, 1), angle=180), pivot=(0.9, 0.0, 0.0)),
    ],
)
"""


def test_accept_audits_what_it_promotes_as_update_does(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    """A frame whose only change is a missing golden is no exception: a clipped one is
    refused with update's words, and an accepted one's manifest entry has its audit."""
    project.write_scene("tiny", [0])
    assert main(["update", *project.args()]) == 0
    project.write_script("tiny", CLIPPED)
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    status, out, _ = run(capsys, "update", *project.args())
    assert status == 1
    refused_by_update = next(line for line in out.splitlines() if "audit:" in line)
    before = project.snapshot()
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 1
    refusal = next(line for line in out.splitlines() if line.startswith("REFUSED"))
    assert refusal.startswith("REFUSED tiny/far: audit: ")
    assert refusal.partition("audit: ")[2] == refused_by_update.partition("audit: ")[2]
    assert project.snapshot() == before
    project.write_scene("tiny", [0, 40])  # a frame that is not clipped, missing its golden
    assert main(["check", *project.args("--out", str(project.out))]) == 1
    status, out, _ = run(capsys, *accept(project=project))
    assert status == 0, out
    manifest = json.loads((project.golden / "tiny" / "manifest.json").read_text())
    audit = manifest["frames"]["a040"]["audit"]
    assert set(audit) >= {"coverage", "margin_px", "insensitive"}
    assert audit["coverage"] > 0.02


def test_an_evidence_file_that_is_a_git_lfs_pointer_is_named_as_one(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    pointer = project.out / "tiny" / "a040.actual.png"
    pointer.write_text(
        "version https://git-lfs.github.com/spec/v1\noid sha256:" + "0" * 64 + "\nsize 1234\n"
    )
    before = project.snapshot()
    status, out, _ = run(capsys, *accept("tiny/a040", project=project))
    assert status == 1
    assert f"REFUSED tiny/a040: {pointer} is a Git LFS pointer, not an image: " in out
    assert "fetch it with `git lfs pull`" in out
    assert project.snapshot() == before


def test_accept_takes_a_shell_style_pattern_of_frames(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    regressed(project, capsys)
    status, out, _ = run(capsys, *accept("tiny/a1*", project=project))
    assert status == 0, out
    assert "ADDED   tiny/a120" in out
    assert "tiny/a040" not in out  # failing too, but not matched
    status, _, err = run(capsys, *accept("tiny/z*", project=project))
    assert status == 2
    assert "tiny/z*: matches no frame of 'tiny'; its frames: a000, a040, a090, a120" in err

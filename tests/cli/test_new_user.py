"""What a new user trips over (issues #24 and #26), driven in process through ``main(argv)``:
checks that keep the default agreement, a list filter, audit against the goldens, frames
named where a scene is taken, an LFS pointer, odd file names, and what each line says."""

from __future__ import annotations

import json

import pytest

from harness.cli import main
from tests.conftest import Project

LFS_POINTER = (
    "version https://git-lfs.github.com/spec/v1\n"
    "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    "size 1234\n"
)

# Two frames that differ, with one check of the scene's own and one frame exempted from
# agreement: the trial's scene, which lost 56 agreement checks to `checks=[differ(...)]`.
PAIR = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene, differ

SCENE = Scene(
    name="pair",
    size=(64, 64),
    frames=[Pose(name=f"a{{angle}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=angle),
                 pivot=(0.2, 0.0, 0.1)) for angle in (10, 50)],
    checks=[differ("a10", "a50")],{extra}
)
"""


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# ------------------------------------------------- checks add to the default agreement
def test_a_scenes_checks_keep_every_representations_agreement(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script("pair", PAIR.format(extra=""))
    status, out, _ = run(capsys, "list", *project.args())
    assert status == 0
    assert "pair             2 frames    7 checks" in out  # 2 × 3 agreements and the differ
    assert run(capsys, "update", *project.args())[0] == 0
    status, out, err = run(capsys, "check", "-q", *project.args("--out", str(project.out)))
    assert status == 0, out + err
    checks = json.loads((project.out / "results.json").read_text())["scenes"][0]["checks"]
    assert [(c["first"], c["expect"], c["second"]) for c in checks][:3] == [
        ("a10:quaternion", "agree", f"a10:{representation}")
        for representation in ("matrix", "euler", "axis_angle")
    ]
    assert checks[-1]["expect"] == "differ"


def test_an_agreement_exemption_is_recorded_in_the_manifest_and_listed(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    reason = "its Euler path is the one under test"
    project.write_script(
        "pair", PAIR.format(extra=f'\n    agreement_exempt={{"a50": "{reason}"}},')
    )
    status, out, _ = run(capsys, "list", *project.args())
    assert status == 0
    assert "pair             2 frames    4 checks" in out
    assert out.rstrip().endswith("  agreement exempt: 1 frame")
    assert run(capsys, "update", *project.args())[0] == 0
    manifest = json.loads((project.golden / "pair" / "manifest.json").read_text())
    assert manifest["frames"]["a50"]["audit"]["agreement_exempt"] == reason
    assert "agreement_exempt" not in manifest["frames"]["a10"]["audit"]
    out = run(capsys, "list", "--frames", *project.args())[1]
    block = out[out.index("    a50") :]
    assert f"        agreement exempt: {reason}" in block


# ------------------------------------------------------------------ list SCENE…
def test_list_takes_the_scenes_to_list(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tumble")
    project.write_scene("other")
    project.write_script("broken", "raise RuntimeError('no')\n")
    status, out, _ = run(capsys, "list", "--frames", "tumble", *project.args())
    assert status == 0  # the broken script is not among those listed
    assert out.splitlines()[0].startswith("tumble ")
    assert "other" not in out
    assert "broken" not in out
    assert "    a040" in out
    status, _, err = run(capsys, "list", "nope", *project.args())
    assert status == 2
    assert "unknown scene 'nope'; known scenes: broken, other, tumble" in err


# ---------------------------------------------------- a frame where a scene is taken
@pytest.mark.parametrize("command", ["check", "list", "audit"])
def test_an_unknown_frame_is_named_with_the_frames_the_scene_has(
    capsys: pytest.CaptureFixture[str], project: Project, command: str
) -> None:
    project.write_scene("spin", [0, 40])
    status, _, err = run(capsys, command, "spin/no_such_frame", *project.args())
    assert status == 2
    assert err == (
        f"harness {command}: unknown frame 'no_such_frame' in scene 'spin' "
        "('spin/no_such_frame'); its frames: a000, a040\n"
    )
    status, _, err = run(capsys, command, "spin/a040", *project.args())
    assert status == 2
    assert "'spin/a040': this command takes whole scenes; name the scene, 'spin'" in err


# ------------------------------------------------------------------ audit --golden
def test_audit_takes_golden_and_names_goldens_recorded_without_an_audit(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40])
    assert main(["update", *project.args()]) == 0
    path = project.golden / "tiny" / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["frames"]["a040"]["audit"] = {}  # as an accept that did not audit wrote it
    path.write_text(json.dumps(manifest))
    capsys.readouterr()
    status, out, _ = run(capsys, "audit", *project.args())
    assert status == 0
    notes = [line for line in out.splitlines() if line.startswith("NOTE")]
    update = f"harness update tiny/a040 --scenes {project.scenes} --golden {project.golden}"
    assert notes == [
        "NOTE    tiny/a000  no render could show pivot_x, pivot_y, pivot_z (not rendered): "
        "(I - R) delta = 0: the rotation is the identity",
        "NOTE    tiny/a040  its golden's manifest entry records no audit; "
        f"record this one with: {update}",
    ]
    assert out.splitlines()[-1].startswith(
        "audit: 2 frames trusted, 0 exempt, 0 refused; 1 frame has pivot shifts that no "
        "render could show (the NOTE lines; not rendered); every frame must stay 2px inside"
    )
    assert main(["update", "tiny/a040", *project.args()]) == 0
    capsys.readouterr()
    assert "records no audit" not in run(capsys, "audit", *project.args())[1]


# --------------------------------------------------------------- a Git LFS pointer
def test_a_golden_that_is_a_git_lfs_pointer_says_so_in_one_line(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny", [0, 40])
    assert main(["update", *project.args()]) == 0
    golden = project.golden / "tiny" / "a040.png"
    golden.write_text(LFS_POINTER)
    capsys.readouterr()
    status, out, err = run(capsys, "check", "-q", *project.args("--out", str(project.out)))
    assert status == 1
    assert err == ""
    message = f"{golden} is a Git LFS pointer, not an image: fetch it with `git lfs pull`"
    lines = out.splitlines()
    assert lines[lines.index("ERROR   tiny/a040") + 1].startswith(f"        {message}")
    status, _, err = run(capsys, "diff", str(golden), str(golden))
    assert (status, err) == (2, f"harness diff: {message}\n")


# ------------------------------------------------------ a file name with a newline
@pytest.mark.parametrize("command", ["list", "check", "audit"])
def test_a_script_named_with_control_characters_is_one_escaped_error_line(
    capsys: pytest.CaptureFixture[str], project: Project, command: str
) -> None:
    project.write_scene("tiny", [0])
    project.write_script("bad\nname\t\x1b[2J", "raise ValueError('no')\n")
    extra = ["--out", str(project.out)] if command == "check" else []
    status, out, _ = run(capsys, command, *project.args(*extra))
    assert status == 1
    assert "\x1b" not in out
    assert "\t" not in out
    errors = [line for line in out.splitlines() if "ERROR" in line]
    assert len(errors) == 1, out
    assert "bad\\nname\\t\\x1b[2J" in errors[0]
    assert f"{project.scenes}/bad\\nname\\t\\x1b[2J.py:1: raised ValueError: no" in errors[0]


# -------------------------------------------------------------- what a line says
ORBIT = """
from harness.frames import Pose
from harness.rotations import AxisAngle
from harness.scene import Scene

SCENE = Scene(
    name="orbit",
    size=(96, 96),
    frames=[Pose(name="gone", rotation=AxisAngle(axis=(0.9, 1.4, 0), angle=180),
                 pivot=(-1.4, 0.9, 0.0))],
)
"""


def test_a_clipped_frame_says_which_edges(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_script("orbit", ORBIT)
    status, out, _ = run(capsys, "audit", *project.args())
    assert status == 1
    assert (
        "REFUSED orbit/gone  audit: clipped: the cube touches the top and left edges of the "
        "image (it must stay 2px inside every edge)"
    ) in out


def test_a_failing_check_labels_its_images_by_representation(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    cannot_hold = 'differ("a10", "a10:matrix")'  # the two paths agree
    project.write_script("pair", PAIR.format(extra="").replace('differ("a10", "a50")', cannot_hold))
    status, out, _ = run(capsys, "check", "-q", *project.args("--out", str(project.out)))
    assert status == 1
    lines = out.splitlines()
    start = lines.index("FAIL    pair: a10:quaternion differ a10:matrix")
    labels = [line.split()[0] for line in lines[start + 1 :] if line.startswith(" " * 8)][:5]
    assert "golden" not in labels
    assert "actual" not in labels
    assert labels[-3:] == ["a10:quaternion", "a10:matrix", "diff"]

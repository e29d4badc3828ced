"""Kill ``harness update`` with SIGKILL, at random moments and aimed at each commit step,
and count what a kill may never leave: lost or torn files, mixed scenes, leftovers.

    PYTHONPATH=. .venv/bin/python scripts/kill_trials.py --random 50 --aimed 2

Each trial flips every scene between two sets of angles (A and B, which share
some frames), starts an update and kills it; then every scene folder must be
wholly A or wholly B: exactly the files its manifest names, each file's
SHA-256 the one recorded.  A final update must recover and leave no
``.harness-*`` names behind.  Figures are printed; the exit status is 1 if
any trial left something wrong.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from harness.files.bounded_files import sha256_bounded
from harness.store.golden import MANIFEST, GoldenStore
from harness.store.journal import EXCHANGE_STEPS

ROOT = Path(__file__).resolve().parent.parent
SCENES = ("alpha", "beta", "gamma")
ANGLES = {"A": list(range(0, 360, 30)), "B": list(range(0, 360, 45))}
SCENE = """
from harness.scene.frames import Pose
from harness.geometry.rotations import AxisAngle
from harness.scene.scene import Scene
SCENE = Scene(name="{name}", size=(64, 64), frames=[
    Pose(name=f"a{{a:03d}}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=a), pivot=(0.2, 0, 0.1))
    for a in {angles}])
"""
AIMED = """
import os, sys
from harness.store import journal
from harness.cli import main
step, scene = sys.argv[1], sys.argv[2]
def kill(name):
    if name == step and os.path.exists(os.path.join("golden", ".harness-lock")):
        ours = (f".harness-staged-{scene}-", f".harness-old-{scene}-")
        staged = [p for p in os.listdir("golden") if p.startswith(ours)]
        if staged:
            os.kill(os.getpid(), 9)
journal.on_step = kill
sys.exit(main(["update"]))
"""


def write_scenes(project: Path, version: str) -> None:
    for name in SCENES:
        text = SCENE.format(name=name, angles=ANGLES[version])
        (project / "scenes" / f"{name}.py").write_text(text)


def verdict(project: Path) -> list[str]:
    """What is wrong with the golden folder: empty when every scene is whole."""
    store, problems = GoldenStore(project / "golden"), []
    for name in SCENES:
        folder = store.root / name
        if not folder.is_dir():
            continue
        try:
            manifest = store.manifest(name)
        except Exception as exc:  # any failure is a finding
            problems.append(f"{name}: {exc}")
            continue
        if manifest is None:
            problems.append(f"{name}: folder without a manifest")
            continue
        named = {MANIFEST} | {f"{f}{s}" for f in manifest.frames for s in (".png", ".depth.exr")}
        found = {p.name for p in folder.iterdir()}
        if found != named:
            problems.append(f"{name}: files {sorted(found ^ named)} lost or extra")
        for frame, entry in manifest.frames.items():
            paths = store.paths(name, frame)
            for path, expected in (
                (paths.color, entry.png_sha256),
                (paths.depth, entry.exr_sha256),
            ):
                try:
                    if sha256_bounded(path) != expected:
                        problems.append(f"{path.name}: torn (hash differs from the manifest)")
                except Exception:  # unreadable: lost
                    problems.append(f"{path.name}: lost")
        angles = sorted(int(e.inputs["axis_angle"]["angle_deg"]) for e in manifest.frames.values())
        if angles not in ANGLES.values():
            problems.append(f"{name}: mixed scene, angles {angles}")
    return problems


def golden_version(project: Path, scene: str) -> str:
    """``A`` or ``B``: the angle set ``scene``'s goldens hold now."""
    manifest = GoldenStore(project / "golden").manifest(scene)
    assert manifest is not None
    angles = sorted(int(e.inputs["axis_angle"]["angle_deg"]) for e in manifest.frames.values())
    return "A" if angles == ANGLES["A"] else "B"


def run_update(project: Path, env: dict[str, str], argv: list[str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        argv, cwd=project, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--random", type=int, default=50, help="random kills")
    parser.add_argument("--aimed", type=int, default=2, help="kills per commit step and scene")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HARNESS_BACKEND": "osmesa"}
    plain = [sys.executable, "-m", "harness", "update"]
    project = Path(tempfile.mkdtemp(prefix="kill-trials-"))
    (project / "scenes").mkdir()
    write_scenes(project, "A")
    started = time.monotonic()
    subprocess.run(plain, cwd=project, env=env, check=True, capture_output=True)
    duration = time.monotonic() - started
    bad, killed = 0, {"random": 0, "aimed": 0}
    trials = [("random", "", "")] * args.random + [
        ("aimed", step, scene) for step in EXCHANGE_STEPS for scene in SCENES
    ] * args.aimed
    for kind, step, scene in trials:
        current = golden_version(project, scene or SCENES[0])
        version = "B" if current == "A" else "A"  # every scene (the aimed one at least) changes
        write_scenes(project, version)
        if kind == "random":
            process = run_update(project, env, plain)
            time.sleep(rng.uniform(0.3, duration * 0.95))
            process.send_signal(signal.SIGKILL)
        else:
            process = run_update(project, env, [sys.executable, "-c", AIMED, step, scene])
        killed[kind] += process.wait() == -signal.SIGKILL
        problems = verdict(project)
        bad += bool(problems)
        for problem in problems:
            print(f"  {kind} kill: {problem}")
    final = subprocess.run(plain, cwd=project, env=env, capture_output=True, text=True)
    leftovers = [p.name for p in (project / "golden").iterdir() if p.name.startswith(".harness")]
    problems = verdict(project)
    print(
        f"kill_trials: {args.random} random kills ({killed['random']} landed before the update "
        f"ended), {len(trials) - args.random} aimed at the commit steps "
        f"{', '.join(EXCHANGE_STEPS)} ({killed['aimed']} landed); {bad} trials left a lost, "
        f"torn or mixed scene; final update exit {final.returncode}, {len(problems)} problems, "
        f"{len(leftovers)} leftovers; one update takes {duration:.2f} s"
    )
    return 1 if bad or problems or leftovers or final.returncode else 0


if __name__ == "__main__":
    sys.exit(main())

"""harness.store.journal: a scene's update is one atomic step, under faults, kills and concurrency.

Every test ends by asking :func:`scene_state`, which accepts a scene folder
only if it is wholly one version: exactly the files its manifest names,
each with the hash the manifest records, and the manifest itself one of the
versions written.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from harness.render.image import RenderedImage
from harness.scene.tolerance import Tolerance
from harness.store import journal
from harness.store.golden import MANIFEST, GoldenStore, SceneUpdate, remove_scene
from harness.store.lock import LockHeld, golden_lock
from tests.store.test_golden import PROVENANCE

ROOT = Path(__file__).resolve().parents[2]
OLD = {"a": 1, "b": 2, "c": 3}
NEW = {"a": 1, "b": 5, "d": 4}  # a unchanged, b changed, c removed, d added


def image(seed: int) -> RenderedImage:
    rng = np.random.default_rng(seed)
    return RenderedImage(
        color=rng.integers(0, 256, (8, 8, 3), dtype=np.uint8),
        depth=rng.uniform(1, 2, (8, 8)).astype(np.float32),
    )


def write(store: GoldenStore, frames: dict[str, int]) -> tuple[str, ...]:
    update = SceneUpdate(store, "scene", Tolerance(), PROVENANCE)
    try:
        for name, seed in frames.items():
            update.add(name, image(seed), {"seed": seed})
        return update.commit()
    except BaseException:
        update.discard()
        raise


def scene_state(store: GoldenStore) -> str:
    """``old``, ``new`` or ``absent``; anything torn or mixed fails the test."""
    folder = store.root / "scene"
    if not folder.exists():
        return "absent"
    manifest = store.manifest("scene")
    assert manifest is not None, "a scene folder without a manifest"
    names = {p.name for p in folder.iterdir()}
    expected = {MANIFEST} | {f"{f}{s}" for f in manifest.frames for s in (".png", ".depth.exr")}
    assert names == expected, f"files {sorted(names)} but the manifest names {sorted(expected)}"
    seeds = {frame: entry.inputs["seed"] for frame, entry in manifest.frames.items()}
    for frame, seed in seeds.items():
        loaded = store.load("scene", frame, (8, 8))
        assert loaded.same_pixels(image(seed)), f"{frame}: torn: pixels of another version"
        assert store.fast_match(manifest, "scene", frame, image(seed))
    for version, frames in (("old", OLD), ("new", NEW)):
        if seeds == frames:
            return version
    raise AssertionError(f"mixed scene: {seeds}")


def leftovers(root: Path) -> list[str]:
    return sorted(p.name for p in root.iterdir() if p.name != "scene")


def assert_recovered(store: GoldenStore, *, before: str) -> None:
    """After :func:`journal.recover` the scene is whole and nothing is left over.

    ``before`` is what a check saw first: the same version, except that a
    kill between a swap's two renames leaves the scene absent (a check sees
    it missing, never torn), which recovery rolls forward.
    """
    journal.recover(store.root)
    after = scene_state(store)
    assert after in {"old", "new"}
    assert after == before or (before == "absent" and after == "new")
    assert leftovers(store.root) == []


class Fault(Exception):
    pass


@pytest.mark.parametrize("step", journal.EXCHANGE_STEPS)
def test_a_fault_at_any_step_of_a_commit_leaves_the_scene_wholly_old_or_new(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, step: str
) -> None:
    store = GoldenStore(tmp_path)
    write(store, OLD)

    def fail(name: str) -> None:
        if name == step:
            raise Fault(name)

    monkeypatch.setattr(journal, "on_step", fail)
    with pytest.raises(Fault):
        write(store, NEW)
    monkeypatch.setattr(journal, "on_step", journal._no_fault)
    assert_recovered(store, before=scene_state(store))
    write(store, NEW)
    assert scene_state(store) == "new"


@pytest.mark.parametrize("step", journal.CREATE_STEPS)
def test_a_fault_while_a_scene_is_first_written_leaves_it_absent_or_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, step: str
) -> None:
    store = GoldenStore(tmp_path)
    monkeypatch.setattr(journal, "on_step", lambda name: (_ for _ in ()).throw(Fault(name)))
    with pytest.raises(Fault):
        write(store, OLD)
    journal.recover(tmp_path)
    assert scene_state(store) == "absent"
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("step", journal.REMOVE_STEPS)
def test_a_fault_while_a_scene_is_removed_leaves_it_whole_or_gone(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, step: str
) -> None:
    store = GoldenStore(tmp_path)
    write(store, OLD)

    def fail(name: str) -> None:
        if name == step:
            raise Fault(name)

    monkeypatch.setattr(journal, "on_step", fail)
    with pytest.raises(Fault):
        remove_scene(store, "scene")
    journal.recover(tmp_path)
    assert scene_state(store) in {"old", "absent"}
    assert leftovers(tmp_path) == []


KILLED_UPDATE = """
import os, sys
from pathlib import Path
from harness.store import journal
from harness.store.golden import GoldenStore
from tests.store.test_journal import NEW, write

root, step = Path(sys.argv[1]), sys.argv[2]
journal.on_step = lambda name: os._exit(9) if name == step else None
write(GoldenStore(root), NEW)
"""


@pytest.mark.parametrize("step", journal.EXCHANGE_STEPS)
def test_kill_9_at_any_step_of_a_commit_loses_nothing(tmp_path: Path, step: str) -> None:
    store = GoldenStore(tmp_path)
    write(store, OLD)
    killed = subprocess.run(
        [sys.executable, "-c", KILLED_UPDATE, str(tmp_path), step],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert killed.returncode == 9, killed.stderr
    assert_recovered(store, before=scene_state(store))


def test_leftovers_of_a_killed_first_update_go_even_when_the_script_is_gone(
    tmp_path: Path,
) -> None:
    store = GoldenStore(tmp_path)
    update = SceneUpdate(store, "gone", Tolerance(), PROVENANCE)
    update.add("a", image(1), {"seed": 1})  # then killed: never committed nor discarded
    legacy = tmp_path / "old" / ".staged-a.png"  # what older versions left in a folder
    legacy.parent.mkdir()
    legacy.write_bytes(b"half")
    assert leftovers(tmp_path)
    notes = journal.recover(tmp_path)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["old"]
    assert notes == ["removed 2 leftovers of interrupted updates"]


def test_staged_names_are_unique_to_each_update(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    first = SceneUpdate(store, "scene", Tolerance(), PROVENANCE)
    second = SceneUpdate(store, "scene", Tolerance(), PROVENANCE)
    first.add("a", image(1), {"seed": 1})
    second.add("a", image(2), {"seed": 2})
    assert first.staging != second.staging
    second.discard()
    assert first.staging.is_dir()  # one update never deletes another's files
    first.discard()


def test_a_reader_holds_the_old_folder_until_it_is_done(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, OLD)
    reader = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(
                """
                import sys, time
                from pathlib import Path
                from harness.store.golden import GoldenStore
                store = GoldenStore(Path(sys.argv[1]))
                with store.reading("scene"):
                    print("reading", flush=True)
                    first = store.manifest("scene")
                    time.sleep(1.0)
                    print(first == store.manifest("scene"), flush=True)
                """
            ),
            str(tmp_path),
        ],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE,
        text=True,
    )
    with reader:
        assert reader.stdout is not None
        assert reader.stdout.readline().strip() == "reading"
        write(store, NEW)  # waits for the reader, then swaps
        assert reader.stdout.readline().strip() == "True"  # it saw one version throughout
        assert reader.wait(timeout=60) == 0
    assert scene_state(store) == "new"


WAITING_READER = """
import sys
from pathlib import Path
from harness.store.golden import GoldenStore
from tests.store.test_journal import scene_state

store = GoldenStore(Path(sys.argv[1]))
print("ready", flush=True)
sys.stdin.readline()
with store.reading("scene"):
    print(scene_state(store), flush=True)
"""


def test_a_check_never_finds_the_scene_missing_between_the_two_renames(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    store = GoldenStore(tmp_path)
    write(store, OLD)
    reader = subprocess.Popen([sys.executable, "-c", WAITING_READER, str(tmp_path)],
                              env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)  # fmt: skip
    with reader:
        assert reader.stdin is not None
        assert reader.stdout is not None
        assert reader.stdout.readline().strip() == "ready"

        def open_between(name: str) -> None:
            if name == "move-new-in":  # the old folder is aside, the new one not yet in
                assert reader.stdin is not None
                reader.stdin.write("go\n")
                reader.stdin.flush()
                time.sleep(0.5)  # the reader opens the scene now, or waits for the rename

        monkeypatch.setattr(journal, "on_step", open_between)
        write(store, NEW)
        assert reader.stdout.readline().strip() == "new"
        assert reader.wait(timeout=60) == 0


CONCURRENT_WRITER = """
import sys
from pathlib import Path
from harness.store import journal
from harness.store.golden import GoldenStore
from harness.store.lock import golden_lock, LockHeld
from tests.store.test_journal import NEW, OLD, write

root, version = Path(sys.argv[1]), sys.argv[2]
store, refused = GoldenStore(root), 0
for _ in range(12):
    try:
        with golden_lock(root, command=f"writer {version}", wait_s=30):
            journal.recover(root)
            write(store, NEW if version == "new" else OLD)
    except LockHeld:
        refused += 1
print(refused)
"""

CONCURRENT_READER = """
import sys, time
from pathlib import Path
from harness.store.golden import GoldenStore
from tests.store.test_journal import scene_state

store, seen, done = GoldenStore(Path(sys.argv[1])), set(), Path(sys.argv[2])
while not done.exists():  # until both writers have finished
    with store.reading("scene"):
        seen.add(scene_state(store))
print(" ".join(sorted(seen)))
"""


@pytest.mark.slow
@pytest.mark.parametrize("trial", range(4))
def test_two_concurrent_updates_and_a_check_never_see_a_torn_scene(
    tmp_path: Path, trial: int
) -> None:
    store = GoldenStore(tmp_path)
    write(store, OLD)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    run = [sys.executable, "-c"]
    writers = [
        subprocess.Popen([*run, CONCURRENT_WRITER, str(tmp_path), v], env=env, cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for v in ("new", "old")
    ]  # fmt: skip
    done = tmp_path.parent / f"{tmp_path.name}.done"
    reader = subprocess.Popen([*run, CONCURRENT_READER, str(tmp_path), str(done)],
                              env=env, cwd=ROOT, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)  # fmt: skip
    for writer in writers:
        out, err = writer.communicate(timeout=120)
        assert writer.returncode == 0, err
        assert out.strip() == "0", "a writer was refused although it waited"
    done.touch()
    seen, err = reader.communicate(timeout=120)
    assert reader.returncode == 0, err
    assert seen.split(), "the reader read nothing while the writers wrote"
    assert set(seen.split()) <= {"old", "new"}
    assert scene_state(store) in {"old", "new"}
    assert leftovers(tmp_path) == []


def test_a_second_writer_waits_then_refuses_naming_the_holder(tmp_path: Path) -> None:
    with (
        golden_lock(tmp_path, command="harness update spin"),
        pytest.raises(LockHeld) as refused,
        golden_lock(tmp_path, command="harness update", wait_s=0.2),
    ):
        pass
    message = str(refused.value)
    assert f"held by pid {os.getpid()}" in message
    assert "(harness update spin)" in message
    assert "\n" not in message
    assert leftovers(tmp_path) == []


KILLED_HOLDER = """
import os, sys
from pathlib import Path
from harness.store.lock import golden_lock
with golden_lock(Path(sys.argv[1]), command="harness update killed"):
    os.kill(os.getpid(), 9)
"""


def test_the_lock_of_a_killed_holder_is_free_at_once(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    argv = [sys.executable, "-c", KILLED_HOLDER, str(tmp_path)]
    killed = subprocess.run(argv, env=env, cwd=ROOT, timeout=60)
    assert killed.returncode == -9
    assert (
        json.loads((tmp_path / ".harness-lock").read_text())["command"] == "harness update killed"
    )
    with golden_lock(tmp_path, command="harness update", wait_s=0):
        assert json.loads((tmp_path / ".harness-lock").read_text())["pid"] == os.getpid()
    assert not (tmp_path / ".harness-lock").exists()

"""harness.store.golden: where goldens live, the manifest, the fast path and atomic updates."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from harness.errors import GoldenError
from harness.render.image import RenderedImage
from harness.render.provenance import Provenance
from harness.scene.tolerance import Tolerance
from harness.store import journal
from harness.store.golden import MANIFEST, GoldenStore, SceneUpdate, UpdateOutcome

PROVENANCE = Provenance(
    backend="osmesa", gl_renderer="llvmpipe", gl_version="4.5 Mesa 22.3.6", mesa_version="22.3.6",
    pyrender="0.1.45", pyopengl="3.1.10", numpy="2", cpu_vendor="v", cpu_model="m",
)  # fmt: skip


def image(seed: int) -> RenderedImage:
    rng = np.random.default_rng(seed)
    return RenderedImage(
        color=rng.integers(0, 256, (8, 8, 3), dtype=np.uint8),
        depth=rng.uniform(1, 2, (8, 8)).astype(np.float32),
    )


@dataclass(frozen=True)
class Written:
    outcomes: dict[str, UpdateOutcome]
    removed: tuple[str, ...]


def write(
    store: GoldenStore, frames: dict[str, int], provenance: Provenance = PROVENANCE
) -> Written:
    update = SceneUpdate(store, "scene", Tolerance(), provenance)
    outcomes = {
        name: update.add(name, image(seed), {"seed": seed}) for name, seed in frames.items()
    }
    return Written(outcomes=outcomes, removed=update.commit())


@pytest.mark.parametrize("bad", ["../up", "a/b", "a\\b", "", ".hidden", "Spin", "x" * 65, "a b"])
def test_paths_refuse_names_that_could_leave_the_store(tmp_path: Path, bad: str) -> None:
    store = GoldenStore(tmp_path)
    with pytest.raises(GoldenError, match="not allowed"):
        store.paths(bad, "frame")
    with pytest.raises(GoldenError, match="not allowed"):
        store.paths("scene", bad)


def test_paths_layout(tmp_path: Path) -> None:
    paths = GoldenStore(tmp_path).paths("spin", "inside_000")
    assert paths.color == tmp_path / "spin" / "inside_000.png"
    assert paths.depth == tmp_path / "spin" / "inside_000.depth.exr"


def test_manifest_records_hashes_inputs_and_provenance(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    manifest = store.manifest("scene")
    assert manifest is not None
    entry = manifest.frames["a"]
    assert entry.color_sha256 == image(1).color_sha256
    assert entry.inputs == {"seed": 1}
    assert manifest.provenance["gl_renderer"] == "llvmpipe"
    assert manifest.tolerance == Tolerance().to_dict()


def snapshot(root: Path) -> dict[str, bytes]:
    files = sorted(p for p in root.rglob("*") if p.is_file())
    return {str(p.relative_to(root)): p.read_bytes() for p in files}


def test_another_cpu_with_the_same_pixels_changes_no_byte(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1, "b": 2})
    made = snapshot(tmp_path)
    amd = replace(PROVENANCE, cpu_vendor="AuthenticAMD", cpu_model="AMD EPYC 7B13")
    again = write(store, {"a": 1, "b": 2}, amd)
    assert set(again.outcomes.values()) == {UpdateOutcome.UNCHANGED}
    assert snapshot(tmp_path) == made
    for name, data in made.items():  # nothing of either machine is in any file
        assert b"AuthenticAMD" not in data, name
        assert b"4.5 Mesa" not in data, name


def test_another_gl_renderer_rewrites_the_manifest_and_no_pixel_file(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    made = snapshot(tmp_path)
    wider = replace(PROVENANCE, gl_renderer="llvmpipe (LLVM 15.0.6, 128 bits)")
    again = write(store, {"a": 1}, wider)
    assert again.outcomes == {"a": UpdateOutcome.CHANGED}  # judged by another renderer
    now = snapshot(tmp_path)
    assert {name for name in made if now[name] != made[name]} == {f"scene/{MANIFEST}"}
    manifest = store.manifest("scene")
    assert manifest is not None
    assert manifest.provenance == {"backend": "osmesa", "gl_renderer": wider.gl_renderer}


def test_fast_path_needs_matching_pixels_and_untouched_files(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    manifest = store.manifest("scene")
    assert store.fast_match(manifest, "scene", "a", image(1))
    assert not store.fast_match(manifest, "scene", "a", image(2))
    assert not store.fast_match(manifest, "scene", "b", image(1))
    png = store.paths("scene", "a").color
    png.write_bytes(png.read_bytes() + b"\0")  # the file changed behind the manifest's back
    assert not store.fast_match(manifest, "scene", "a", image(1))


def test_load_decodes_what_was_written(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    loaded = store.load("scene", "a", (8, 8))
    assert loaded.same_pixels(image(1))
    with pytest.raises(GoldenError, match=r"a\.png: golden is 8x8, the scene renders 16x16"):
        store.load("scene", "a", (16, 16))
    with pytest.raises(GoldenError, match=r"b\.png: no such file"):
        store.load("scene", "b", (8, 8))


def test_corrupt_manifest_names_the_file(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    (tmp_path / "scene" / MANIFEST).write_text("{not json")
    with pytest.raises(GoldenError, match=r"manifest\.json: corrupt manifest"):
        store.manifest("scene")


def test_unchanged_frames_are_not_rewritten(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1, "b": 2})
    png = store.paths("scene", "a").color
    stamp = png.stat().st_mtime_ns
    update = write(store, {"a": 1, "b": 3})
    assert update.outcomes == {"a": UpdateOutcome.UNCHANGED, "b": UpdateOutcome.CHANGED}
    assert png.stat().st_mtime_ns == stamp


def test_removed_frames_lose_their_goldens(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1, "b": 2})
    update = write(store, {"a": 1})
    assert update.removed == ("b",)
    assert sorted(p.name for p in (tmp_path / "scene").iterdir()) == [
        "a.depth.exr",
        "a.png",
        MANIFEST,
    ]
    assert list(json.loads((tmp_path / "scene" / MANIFEST).read_text())["frames"]) == ["a"]


def test_discard_leaves_the_old_goldens_untouched(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    before = {p.name: p.read_bytes() for p in (tmp_path / "scene").iterdir()}
    update = SceneUpdate(store, "scene", Tolerance(), PROVENANCE)
    update.add("a", image(9), {})
    update.add("new", image(10), {})
    assert {p.name: p.read_bytes() for p in (tmp_path / "scene").iterdir()} == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".harness-staged-scene-")]
    update.discard()
    assert {p.name: p.read_bytes() for p in (tmp_path / "scene").iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene"]


def test_keep_others_leaves_frames_not_staged_as_they_were(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1, "b": 2})
    before = {p.name: p.read_bytes() for p in (tmp_path / "scene").iterdir()}
    old = store.manifest("scene")
    update = SceneUpdate(store, "scene", Tolerance(), PROVENANCE, keep_others=True)
    assert update.add("b", image(3), {"seed": 3}) == UpdateOutcome.CHANGED
    assert update.add("c", image(4), {"seed": 4}) == UpdateOutcome.ADDED
    assert update.commit() == ()
    after = {p.name: p.read_bytes() for p in (tmp_path / "scene").iterdir()}
    assert after["a.png"] == before["a.png"]
    assert after["a.depth.exr"] == before["a.depth.exr"]
    manifest = store.manifest("scene")
    assert old is not None
    assert manifest is not None
    assert sorted(manifest.frames) == ["a", "b", "c"]
    assert manifest.frames["a"] == old.frames["a"]
    assert manifest.frames["b"].color_sha256 == image(3).color_sha256


def test_a_manifest_write_killed_mid_way_is_cleaned_up_by_the_next_update(
    tmp_path: Path,
) -> None:
    store = GoldenStore(tmp_path)
    write(store, {"a": 1})
    leftover = tmp_path / "scene" / f".staged-{MANIFEST}"  # what write_text_atomically leaves
    leftover.write_text("{half a manifest", encoding="utf-8")
    journal.recover(tmp_path)  # what every update does first, holding the lock
    assert not leftover.exists()
    assert sorted(p.name for p in (tmp_path / "scene").iterdir()) == [
        "a.depth.exr",
        "a.png",
        MANIFEST,
    ]


def test_an_update_over_old_goldens_writes_what_an_update_into_nothing_writes(
    tmp_path: Path,
) -> None:
    """Goldens depend only on the present: same pixels with changed inputs (a pivot moved
    where it does not show) still leave the files an update into an empty folder leaves."""
    old, fresh = GoldenStore(tmp_path / "old"), GoldenStore(tmp_path / "fresh")
    present: dict[str, tuple[dict[str, object], int]] = {
        "a": ({"pivot": 0.21}, 1),
        "b": ({"pivot": 0.0}, 2),
    }

    def update(store: GoldenStore, frames: dict[str, tuple[dict[str, object], int]]) -> None:
        staging = SceneUpdate(store, "scene", Tolerance(), PROVENANCE)
        for name, (inputs, seed) in frames.items():
            staging.add(name, image(seed), inputs)
        staging.commit()

    update(old, {**present, "a": ({"pivot": 0.2}, 1)})
    update(old, present)
    update(fresh, present)

    def files(store: GoldenStore) -> dict[str, bytes]:
        return {p.name: p.read_bytes() for p in sorted((store.root / "scene").iterdir())}

    assert files(old) == files(fresh)  # PNG, EXR and manifest, byte for byte
    for frame in present:
        assert old.load("scene", frame, (8, 8)).same_pixels(fresh.load("scene", frame, (8, 8)))
    assert old.manifest("scene").frames["a"].inputs == {"pivot": 0.21}  # type: ignore[union-attr]

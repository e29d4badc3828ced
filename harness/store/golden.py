"""The golden store: ``golden/<scene>/<frame>.png`` (+ ``.depth.exr``) and a manifest per scene.

:class:`GoldenStore` takes a golden folder and gives each frame's golden, its manifest
entry and the hash fast path (:meth:`GoldenStore.paths` is the one place that decides
where a golden lives).  :class:`SceneUpdate` is the only way goldens change: it takes a
scene's rendered frames and commits the scene's new folder whole
(:mod:`harness.store.journal`).  What a manifest records, and what an update keeps or
removes: ``docs/internals.md``, "The golden store".
"""

from __future__ import annotations

import json
import os
import shutil
from contextlib import AbstractContextManager
from dataclasses import asdict, dataclass, field, replace
from enum import StrEnum
from pathlib import Path
from typing import Any

from harness.errors import GoldenError, HarnessError, ImageFileError, SceneError
from harness.files.atomic import fsync_file
from harness.files.bounded_files import FileRefused, read_bounded, sha256_bounded
from harness.files.image_files import read_exr, read_png, write_exr, write_png
from harness.render.image import RenderedImage
from harness.render.provenance import Provenance
from harness.scene.names import check_name
from harness.scene.tolerance import Tolerance
from harness.store import journal
from harness.store.json_values import plain_json
from harness.store.manifest import SCHEMA_VERSION, ManifestInvalid, parse_manifest

MANIFEST = "manifest.json"
MANIFEST_SCHEMA = SCHEMA_VERSION
COLOR_SUFFIX = ".png"
DEPTH_SUFFIX = ".depth.exr"


class UpdateOutcome(StrEnum):
    """What :meth:`SceneUpdate.add` did with a frame's golden."""

    ADDED = "added"
    CHANGED = "changed"
    UNCHANGED = "unchanged"


@dataclass(frozen=True)
class GoldenPaths:
    color: Path
    depth: Path


@dataclass(frozen=True, kw_only=True)
class ManifestEntry:
    color_sha256: str
    depth_sha256: str
    png_sha256: str
    exr_sha256: str
    inputs: dict[str, Any] = field(default_factory=dict)
    audit: dict[str, Any] = field(
        default_factory=dict
    )  # harness.judge.audit.FrameAudit.to_manifest()


@dataclass(frozen=True, kw_only=True)
class Manifest:
    scene: str
    tolerance: dict[str, Any]
    provenance: dict[str, Any]
    frames: dict[str, ManifestEntry]

    def to_json(self) -> str:
        document = {
            "schema": MANIFEST_SCHEMA,
            "scene": self.scene,
            "tolerance": self.tolerance,
            "provenance": self.provenance,
            "frames": {name: asdict(entry) for name, entry in sorted(self.frames.items())},
        }
        return json.dumps(document, indent=2, sort_keys=False) + "\n"


class GoldenStore:
    def __init__(self, root: Path) -> None:
        if root.exists() and not root.is_dir():
            raise GoldenError(f"--golden {root}: is not a folder; name a folder for the goldens")
        self.root = root

    def reading(self, scene: str) -> AbstractContextManager[None]:
        """Hold ``scene``'s folder as it is now while the block reads it (wholly old or new)."""
        return journal.reading(self.scene_dir(scene))

    def scene_dir(self, scene: str) -> Path:
        try:
            check_name("scene", scene)
        except SceneError as exc:
            raise GoldenError(str(exc)) from None
        return self.root / scene

    def paths(self, scene: str, frame: str) -> GoldenPaths:
        """Where the golden of ``scene``/``frame`` lives."""
        folder = self.scene_dir(scene)
        try:
            check_name("frame", frame)
        except SceneError as exc:
            raise GoldenError(str(exc)) from None
        return GoldenPaths(folder / f"{frame}{COLOR_SUFFIX}", folder / f"{frame}{DEPTH_SUFFIX}")

    def manifest(self, scene: str) -> Manifest | None:
        """The scene's manifest, ``None`` if it has none; a corrupt one raises naming the file."""
        path = self.scene_dir(scene) / MANIFEST
        if not os.path.lexists(path):
            return None
        try:
            document = parse_manifest(path, scene)
        except ManifestInvalid as exc:
            raise GoldenError(f"{path}: corrupt manifest ({exc})") from None
        entry_keys = ManifestEntry.__dataclass_fields__
        return Manifest(
            scene=document["scene"],
            tolerance=document["tolerance"],
            provenance=document["provenance"],
            frames={
                name: ManifestEntry(**{k: v for k, v in entry.items() if k in entry_keys})
                for name, entry in document["frames"].items()
            },
        )

    def fast_match(
        self, manifest: Manifest | None, scene: str, frame: str, image: RenderedImage
    ) -> bool:
        """True when the pixels and both golden files are exactly what the manifest records."""
        entry = manifest.frames.get(frame) if manifest else None
        if entry is None:
            return False
        if (entry.color_sha256, entry.depth_sha256) != (image.color_sha256, image.depth_sha256):
            return False
        paths = self.paths(scene, frame)
        return (
            _file_sha256(paths.color) == entry.png_sha256
            and _file_sha256(paths.depth) == entry.exr_sha256
        )

    def load(self, scene: str, frame: str, size: tuple[int, int]) -> RenderedImage:
        """Decode a golden frame; any problem is a :class:`GoldenError` that names the file."""
        paths = self.paths(scene, frame)
        try:  # the header is checked against ``size`` before any pixel is decoded
            color = read_png(paths.color, size=size)
            depth = read_exr(paths.depth, size=size)
        except ImageFileError as exc:
            raise GoldenError(str(exc)) from None
        return RenderedImage(color=color, depth=depth)


class SceneUpdate:
    """Stages one scene's complete new folder, then swaps it in whole (or not at all).

    The caller holds the golden lock (:func:`harness.store.lock.golden_lock`) and
    has run :func:`harness.store.journal.recover`.  Staged files live in a folder
    whose name is unique to this update; nothing outside it is touched until
    :meth:`commit`.  With ``keep_others``, frames not staged keep their
    goldens and manifest entries (``update SCENE/FRAME``, ``accept``);
    otherwise they are removed.
    """

    def __init__(
        self,
        store: GoldenStore,
        scene: str,
        tolerance: Tolerance,
        provenance: Provenance,
        *,
        keep_others: bool = False,
    ) -> None:
        self.store, self.scene, self.keep_others = store, scene, keep_others
        self.folder = store.scene_dir(scene)
        if self.folder.is_symlink() or (self.folder.exists() and not self.folder.is_dir()):
            raise GoldenError(
                f"{self.folder}: is not a real folder; the harness writes no scene through "
                "a link or over a file: move it away, then run update again"
            )
        self.tolerance, self.provenance = tolerance, provenance
        try:
            self.old = store.manifest(scene)
        except GoldenError:
            self.old = None  # every frame is rewritten, and the manifest with them
        self.token = journal.new_token()
        self.staging = journal.staging_folder(store.root, scene, self.token)
        self.entries: dict[str, ManifestEntry] = {}
        self.outcomes: dict[str, UpdateOutcome] = {}
        self.written: set[str] = set()  # frames whose new files are in the staging folder
        self.kept: tuple[str, ...] = ()  # names in the folder no valid manifest names
        self._manifest_text = ""

    def add(
        self,
        frame: str,
        image: RenderedImage,
        inputs: dict[str, Any],
        audit: dict[str, Any] | None = None,
    ) -> UpdateOutcome:
        """Stage ``frame`` (with what the audit found); say whether its golden is added,
        changed or unchanged."""
        paths = self.store.paths(self.scene, frame)
        inputs = plain_json(inputs, f"{self.scene}/{frame}: inputs")
        audit = plain_json(audit, f"{self.scene}/{frame}: audit") if audit is not None else None
        if self._unchanged(frame, image, inputs):
            assert self.old is not None
            old = self.old.frames[frame]
            self.entries[frame] = old if audit is None else replace(old, audit=audit)
            self.outcomes[frame] = UpdateOutcome.UNCHANGED
            return UpdateOutcome.UNCHANGED
        self.staging.mkdir(parents=True, exist_ok=True)
        color, depth = self.staging / paths.color.name, self.staging / paths.depth.name
        write_png(color, image.color)
        write_exr(depth, image.depth)
        for path in (color, depth):
            fsync_file(path)
        self.written.add(frame)
        self.entries[frame] = ManifestEntry(
            color_sha256=image.color_sha256,
            depth_sha256=image.depth_sha256,
            png_sha256=_written_sha256(color),
            exr_sha256=_written_sha256(depth),
            inputs=inputs,
            audit=audit or {},
        )
        outcome = UpdateOutcome.CHANGED if os.path.lexists(paths.color) else UpdateOutcome.ADDED
        self.outcomes[frame] = outcome
        return outcome

    def commit(self) -> tuple[str, ...]:
        """Swap the scene's new folder in, in one step; returns the frames whose goldens were
        removed.  With nothing changed, nothing is written."""
        if self.keep_others and self.old is not None:
            self.entries = {**self.old.frames, **self.entries}
        removed = tuple(sorted(set(self.old.frames) - set(self.entries))) if self.old else ()
        manifest = Manifest(
            scene=self.scene,
            tolerance=self.tolerance.to_dict(),
            provenance=self.provenance.renderer(),
            frames=self.entries,
        )
        self._manifest_text = text = manifest.to_json()
        self.kept = self._unknown_names()
        if not self.written and not removed and _read_text(self.folder / MANIFEST) == text:
            self.discard()
            return ()
        self.staging.mkdir(parents=True, exist_ok=True)
        for frame in set(self.entries) - self.written:  # unchanged: the same files, linked
            paths = self.store.paths(self.scene, frame)
            for path in (paths.color, paths.depth):
                _link_or_copy(path, self.staging / path.name)
        for name in self.kept:
            _carry(self.folder / name, self.staging / name)
        (self.staging / MANIFEST).write_text(text, encoding="utf-8")
        fsync_file(self.staging / MANIFEST)
        journal.swap_in(self.store.root, self.scene, self.staging, self.token)
        return removed

    def discard(self) -> None:
        """Remove whatever was staged; the goldens stay as they were."""
        if os.path.lexists(self.staging):
            journal.remove_tree(self.staging)

    def landed(self) -> bool:
        """Whether the new folder is in place (asked after an interrupted :meth:`commit`)."""
        return bool(self._manifest_text) and (
            _read_text(self.folder / MANIFEST) == self._manifest_text
        )

    def _unchanged(self, frame: str, image: RenderedImage, inputs: Any) -> bool:
        old = self.old.frames.get(frame) if self.old else None
        return (
            old is not None
            and self.old is not None
            and old.inputs == inputs
            and all(self.old.provenance.get(k) == v for k, v in self.provenance.renderer().items())
            and self.store.fast_match(self.old, self.scene, frame, image)
        )

    def _unknown_names(self) -> tuple[str, ...]:
        """Entries of the scene folder that neither the old manifest nor the new one names."""
        if not self.folder.is_dir():
            return ()
        ours = (
            {MANIFEST}
            | _frame_files(self.entries)
            | _frame_files(self.old.frames if self.old else {})
        )
        return tuple(
            sorted(
                p.name
                for p in self.folder.iterdir()
                if p.name not in ours and not p.name.startswith(journal.LEGACY_STAGED)
            )
        )


@dataclass(frozen=True, kw_only=True)
class SceneRemoval:
    """What removing a scene whose script is gone did: the frames removed, the names left
    alone (no valid manifest names them), or why nothing was removed."""

    removed: tuple[str, ...] = ()
    kept: tuple[str, ...] = ()
    refused: str = ""


def remove_scene(store: GoldenStore, scene: str) -> SceneRemoval:
    """Delete a scene's goldens (its script is gone) in one step: only what its valid
    manifest names; a link, an invalid manifest or unknown files are left alone."""
    folder = store.scene_dir(scene)
    if folder.is_symlink() or not folder.is_dir():
        return SceneRemoval(refused=f"{folder}: is not a real folder; left alone")
    try:
        manifest = store.manifest(scene)
    except GoldenError as exc:
        return SceneRemoval(refused=f"{exc}; not a scene of the harness's, left alone")
    if manifest is None:
        return SceneRemoval(refused=f"{folder}: has no manifest; left alone")
    ours = {MANIFEST} | _frame_files(manifest.frames)
    kept = tuple(
        sorted(
            p.name
            for p in folder.iterdir()
            if p.name not in ours and not p.name.startswith(journal.LEGACY_STAGED)
        )
    )
    token = journal.new_token()
    staging = journal.staging_folder(store.root, scene, token) if kept else None
    try:
        if staging is not None:
            staging.mkdir()
            for name in kept:
                _carry(folder / name, staging / name)
        journal.swap_in(store.root, scene, staging, token)
    except GoldenError as exc:
        if staging is not None:
            journal.remove_tree(staging)
        return SceneRemoval(refused=f"{exc}; left alone")
    return SceneRemoval(removed=tuple(sorted(manifest.frames)), kept=kept)


def golden_scenes(store: GoldenStore) -> list[str]:
    """Scene folders under the golden root that hold a manifest (harness names only)."""
    if not store.root.is_dir():
        return []
    names = []
    for path in sorted(store.root.iterdir()):
        try:
            check_name("scene", path.name)
        except SceneError:
            continue
        if os.path.lexists(path / MANIFEST):
            names.append(path.name)
    return names


def _frame_files(frames: dict[str, Any]) -> set[str]:
    return {f"{frame}{suffix}" for frame in frames for suffix in (COLOR_SUFFIX, DEPTH_SUFFIX)}


def _read_text(path: Path) -> str | None:
    try:
        return read_bounded(path).decode("utf-8")
    except (HarnessError, UnicodeDecodeError):
        return None


def _link_or_copy(source: Path, target: Path) -> None:
    """``target`` the same file as ``source``: a hard link, else a flushed copy."""
    try:
        os.link(source, target, follow_symlinks=False)
    except OSError:
        try:
            shutil.copy2(source, target, follow_symlinks=False)
            fsync_file(target)
        except OSError as exc:
            raise GoldenError(f"{source}: cannot be kept: {exc.strerror or exc}") from None


def _carry(source: Path, target: Path) -> None:
    """Bring a user's file over into the new scene folder unchanged."""
    if source.is_symlink():
        os.symlink(os.readlink(source), target)
    elif source.is_file():
        _link_or_copy(source, target)
    else:
        raise GoldenError(
            f"{source}: is not a file the harness wrote, and it cannot carry it over into "
            "the scene's new folder; move it out of the golden folder, then run update again"
        )


def _file_sha256(path: Path) -> str | None:
    """The file's SHA-256; ``None`` if it is not a readable regular file under the cap."""
    try:
        return sha256_bounded(path)
    except (FileRefused, OSError):
        return None


def _written_sha256(path: Path) -> str:
    digest = _file_sha256(path)
    if digest is None:
        raise GoldenError(f"{path}: was just written but cannot be read back")
    return digest

"""The golden store: ``golden/<scene>/<frame>.png`` (+ ``.depth.exr``) and a manifest per scene.

* :meth:`GoldenStore.paths` is the one place that decides where a golden
  lives; it refuses names that could leave ``golden/``.
* ``manifest.json`` records, per frame, the SHA-256 of the pixels (colour and
  depth) and of the two files, the frame's inputs, and for the scene the
  tolerance and the provenance of the renderer that made them.
* The fast path: when a render's pixel hashes and the golden files' hashes
  both match the manifest, the frame passes without decoding anything.
* Goldens change only through :class:`SceneUpdate`: new files are written
  beside the old ones under temporary names, and renamed over them only when
  the whole scene rendered and agreed.  The manifest is replaced last.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass, field, replace
from enum import StrEnum
from pathlib import Path
from typing import Any

from harness.atomic import STAGED_PATTERN, staged_path, write_text_atomically
from harness.compare import Tolerance
from harness.errors import GoldenError, ImageFileError, SceneError
from harness.image import RenderedImage
from harness.image_files import read_exr, read_png, write_exr, write_png
from harness.names import check_name
from harness.provenance import Provenance

MANIFEST = "manifest.json"
MANIFEST_SCHEMA = 1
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
    audit: dict[str, Any] = field(default_factory=dict)  # harness.audit.FrameAudit.to_manifest()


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
        self.root = root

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
        if not path.exists():
            return None
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
            if document.get("schema") != MANIFEST_SCHEMA:
                raise ValueError(f"schema {document.get('schema')!r}, expected {MANIFEST_SCHEMA}")
            return Manifest(
                scene=document["scene"],
                tolerance=document["tolerance"],
                provenance=document["provenance"],
                frames={k: ManifestEntry(**v) for k, v in document["frames"].items()},
            )
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            raise GoldenError(f"{path}: corrupt manifest ({exc})") from None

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
        try:
            color, _ = read_png(paths.color)
            depth = read_exr(paths.depth)
        except ImageFileError as exc:
            raise GoldenError(str(exc)) from None
        width, height = size
        for path, shape in ((paths.color, color.shape[:2]), (paths.depth, depth.shape)):
            if shape != (height, width):
                raise GoldenError(
                    f"{path}: golden is {shape[1]}x{shape[0]}, the scene renders {width}x{height}"
                )
        return RenderedImage(color=color, depth=depth)


class SceneUpdate:
    """Stages one scene's goldens, then swaps them in all together (or not at all).

    With ``keep_others``, frames not staged keep their goldens and manifest
    entries (``update SCENE/FRAME``, ``accept``); otherwise they are removed.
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
        self.tolerance, self.provenance = tolerance, provenance
        try:
            self.old = store.manifest(scene)
        except GoldenError:
            self.old = None  # every frame is rewritten, and the manifest with them
        self.created_folder = not self.folder.exists()
        if not self.created_folder:  # leftovers of an update that was killed mid-way
            for leftover in self.folder.glob(STAGED_PATTERN):
                leftover.unlink()
        self.entries: dict[str, ManifestEntry] = {}
        self.staged: list[tuple[Path, Path]] = []
        self.outcomes: dict[str, UpdateOutcome] = {}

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
        old = self.old.frames.get(frame) if self.old else None
        if old is not None and self.store.fast_match(self.old, self.scene, frame, image):
            self.entries[frame] = old if audit is None else replace(old, audit=audit)
            self.outcomes[frame] = UpdateOutcome.UNCHANGED
            return UpdateOutcome.UNCHANGED
        self.folder.mkdir(parents=True, exist_ok=True)
        staged_color, staged_depth = staged_path(paths.color), staged_path(paths.depth)
        metadata = {
            "scene": self.scene,
            "frame": frame,
            "inputs": json.dumps(inputs, sort_keys=True),
            "provenance": json.dumps(self.provenance.to_dict(), sort_keys=True),
        }
        self.staged += [(staged_color, paths.color), (staged_depth, paths.depth)]
        write_png(staged_color, image.color, metadata)
        write_exr(staged_depth, image.depth)
        self.entries[frame] = ManifestEntry(
            color_sha256=image.color_sha256,
            depth_sha256=image.depth_sha256,
            png_sha256=_written_sha256(staged_color),
            exr_sha256=_written_sha256(staged_depth),
            inputs=inputs,
            audit=audit or {},
        )
        outcome = UpdateOutcome.CHANGED if paths.color.exists() else UpdateOutcome.ADDED
        self.outcomes[frame] = outcome
        return outcome

    def commit(self) -> tuple[str, ...]:
        """Rename the staged files into place, delete goldens of frames that are gone, and
        write the manifest last; returns the frames whose goldens were removed."""
        for staged, final in self.staged:
            os.replace(staged, final)
        self.staged = []
        if self.keep_others and self.old is not None:
            self.entries = {**self.old.frames, **self.entries}
        removed = () if self.keep_others else self._remove_stale()
        manifest = Manifest(
            scene=self.scene,
            tolerance=self.tolerance.to_dict(),
            provenance=self.provenance.to_dict()
            if self._changed() or self.old is None
            else self.old.provenance,
            frames=self.entries,
        )
        text, path = manifest.to_json(), self.folder / MANIFEST
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            write_text_atomically(path, text)
        return removed

    def discard(self) -> None:
        """Remove whatever was staged; the goldens stay as they were."""
        for staged, _ in self.staged:
            staged.unlink(missing_ok=True)
        self.staged = []
        if self.created_folder and self.folder.is_dir() and not any(self.folder.iterdir()):
            self.folder.rmdir()

    def _changed(self) -> bool:
        return any(o != UpdateOutcome.UNCHANGED for o in self.outcomes.values())

    def _remove_stale(self) -> tuple[str, ...]:
        names: set[str] = set()
        for path in self.folder.iterdir():
            for suffix in (DEPTH_SUFFIX, COLOR_SUFFIX):
                if path.name.endswith(suffix) and not path.name.startswith("."):
                    frame = path.name[: -len(suffix)]
                    if frame not in self.entries:
                        path.unlink()
                        names.add(frame)
                    break
        return tuple(sorted(names))


def remove_scene(store: GoldenStore, scene: str) -> tuple[str, ...]:
    """Delete a whole scene's goldens (its script is gone); returns the frames removed."""
    folder = store.scene_dir(scene)
    frames = {p.name[: -len(COLOR_SUFFIX)] for p in folder.glob(f"*{COLOR_SUFFIX}")}
    for path in folder.iterdir():
        if path.is_file():
            path.unlink()
    folder.rmdir()
    return tuple(sorted(frames))


def golden_scenes(store: GoldenStore) -> list[str]:
    """Scene folders under the golden root that hold a manifest."""
    if not store.root.is_dir():
        return []
    return sorted(p.parent.name for p in store.root.glob(f"*/{MANIFEST}"))


def _file_sha256(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def _written_sha256(path: Path) -> str:
    digest = _file_sha256(path)
    if digest is None:
        raise GoldenError(f"{path}: was just written but cannot be read back")
    return digest

"""Goldens that no frame claims: what a ``check`` of the whole suite reports and counts.

:func:`find_orphans` takes a golden store and what a run covered (:class:`Claims`) and gives
each :class:`Orphan` (a frame its scene no longer declares, a scene folder no script
claims, a variant folder of no scene) with the command that removes it.  A script that
fails to load still claims its scene (:attr:`~harness.scene.loader.LoadFailure.name`), and
a partial run judges only what it covered.  Which command removes which:
``docs/internals.md``, "Orphans".
"""

from __future__ import annotations

import shlex
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from harness.errors import GoldenError, SceneError
from harness.scene.names import check_name
from harness.store.golden import COLOR_SUFFIX, DEPTH_SUFFIX, MANIFEST, GoldenStore, golden_scenes
from harness.store.variants import VARIANT_PREFIX

UpdateCommand = Callable[..., str]


@dataclass(frozen=True, kw_only=True)
class Orphan:
    """A golden no frame claims: where it is, which kind, and the command that removes it."""

    path: str
    kind: str  # "frame", "scene" or "variant"
    scene: str
    remove: str

    def note(self) -> str:
        what = {
            "frame": f"{self.scene} declares no such frame",
            "scene": f"no script declares scene {self.scene!r}",
            "variant": f"no script declares scene {self.scene!r}",
        }[self.kind]
        return f"orphan: {self.path}: {what}; remove it with: {self.remove}"

    def to_dict(self) -> dict[str, str]:
        return {"path": self.path, "kind": self.kind, "scene": self.scene, "remove": self.remove}


KINDS = ("frame", "scene", "variant")


def orphan_order(record: Mapping[str, str]) -> tuple[int, str, str]:
    """The order orphans are told in (an :meth:`Orphan.to_dict` record): frames first, by
    scene and path, then scene folders, then variants; a merge of shards sorts by it too."""
    return KINDS.index(record["kind"]), record["scene"], record["path"]


@dataclass(frozen=True, kw_only=True)
class Claims:
    """What a run covered: the frames each of its scenes declares, and whether it looks for
    scene and variant folders that nothing claims (a whole-suite run does)."""

    frames: dict[str, frozenset[str]]  # scene -> the frames it declares
    claimed: frozenset[str]  # every scene some script claims, loaded or not
    whole_suite: bool


def find_orphans(store: GoldenStore, claims: Claims, update: UpdateCommand) -> list[Orphan]:
    """Every orphan within what ``claims`` covers, in a stable order; ``update(*words)`` is
    the shell line of ``update words…`` as this run was invoked."""
    found: list[Orphan] = []
    stores = [store, *_variant_stores(store)]
    for scene, declared in sorted(claims.frames.items()):
        for where in stores:
            found += _frame_orphans(where, scene, declared, _update(update, store, where, scene))
    if claims.whole_suite:
        for where in stores:
            for scene in golden_scenes(where):
                if scene not in claims.claimed:
                    path = _shown(where.scene_dir(scene))
                    if where is store:
                        found.append(Orphan(path=path, kind="scene", scene=scene, remove=update()))
                    else:
                        found.append(
                            Orphan(path=path, kind="variant", scene=scene, remove=f"rm -r {path}")
                        )
    return sorted(found, key=lambda orphan: orphan_order(orphan.to_dict()))


def _frame_orphans(
    store: GoldenStore, scene: str, declared: frozenset[str], update: str
) -> list[Orphan]:
    folder = store.scene_dir(scene)
    if not folder.is_dir():
        return []
    try:
        manifest = store.manifest(scene)
    except GoldenError:
        manifest = None  # a corrupt manifest is the scene's error, told by check
    named = set(manifest.frames) if manifest is not None else set()
    on_disk = {
        path.name.removesuffix(suffix)
        for path in folder.iterdir()
        for suffix in (DEPTH_SUFFIX, COLOR_SUFFIX)
        if path.name.endswith(suffix) and not path.name.endswith(f".actual{suffix}")
    }
    orphans = []
    for frame in sorted((named | on_disk) - declared):
        if not _is_frame_name(frame):
            continue
        files = (folder / f"{frame}{COLOR_SUFFIX}", folder / f"{frame}{DEPTH_SUFFIX}")
        present = [p for p in files if p.exists() or p.is_symlink()]
        path = _shown(present[0]) if present else f"{_shown(folder / MANIFEST)} ({frame})"
        remove = update if frame in named else "rm " + " ".join(_shown(p) for p in present)
        orphans.append(Orphan(path=path, kind="frame", scene=scene, remove=remove))
    return orphans


def _variant_stores(store: GoldenStore) -> list[GoldenStore]:
    if not store.root.is_dir():
        return []
    return [
        GoldenStore(path)
        for path in sorted(store.root.iterdir())
        if path.name.startswith(VARIANT_PREFIX) and path.is_dir() and not path.is_symlink()
    ]


def _update(update: UpdateCommand, store: GoldenStore, where: GoldenStore, scene: str) -> str:
    """The ``update`` that rewrites ``scene`` (or, with ``""``, the whole suite) in ``where``."""
    words = [scene] if scene else []
    if where is not store:
        words += ["--backend", where.root.name.removeprefix(VARIANT_PREFIX), "--variant"]
    return update(*words)


def _is_frame_name(name: str) -> bool:
    try:
        check_name("frame", name)
    except SceneError:
        return False
    return True


def _shown(path: Path) -> str:
    return shlex.quote(str(path))

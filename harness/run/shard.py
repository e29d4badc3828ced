"""Shards: a deterministic, balanced part of a run's work units (``--shard K/N``).

Every machine plans the same units (:mod:`harness.run.units`) from the same
scripts, so every machine can compute every shard.  Units are assigned
greedily, largest first, each to the shard with the fewest renders so far
(ties: the lower shard number); "largest" is by render count, ties broken by
the unit's key (``scene/first-frame``).  The assignment depends only on the
units' keys and render counts: it is the same on every run and every
machine, and no shard has more than the largest unit's renders above the
lightest one.  A shard runs its units in the scenes' declared order.

Scripts that fail to load belong to shard 1, so each appears once.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from harness.errors import UsageError
from harness.run.units import WorkUnit
from harness.store.golden import MANIFEST, GoldenStore
from harness.store.variants import VARIANT_PREFIX


@dataclass(frozen=True, kw_only=True)
class Shard:
    index: int  # 1-based
    total: int

    @classmethod
    def parse(cls, text: str) -> Shard:
        match = re.fullmatch(r"(\d+)/(\d+)", text.strip())
        if not match or not 1 <= int(match[1]) <= int(match[2]):
            raise UsageError(f"--shard {text!r}: expected K/N with 1 <= K <= N, e.g. 1/2")
        return cls(index=int(match[1]), total=int(match[2]))

    def __str__(self) -> str:
        return f"{self.index}/{self.total}"

    def select(self, units: Sequence[WorkUnit]) -> list[WorkUnit]:
        """This shard's units, in the order given."""
        mine = {unit.key for unit in assign(units, self.total)[self.index - 1]}
        return [unit for unit in units if unit.key in mine]


def assign(units: Sequence[WorkUnit], total: int) -> list[list[WorkUnit]]:
    """The units of each of ``total`` shards (largest first, to the least-loaded shard)."""
    shards: list[list[WorkUnit]] = [[] for _ in range(total)]
    loads = [0] * total
    for unit in sorted(units, key=lambda u: (-u.renders, u.key)):
        lightest = min(range(total), key=lambda i: (loads[i], i))
        shards[lightest].append(unit)
        loads[lightest] += unit.renders
    return shards


@dataclass(frozen=True, kw_only=True)
class PlannedScene:
    """A scene as planned: its frames in declared order and its units."""

    scene: str
    script: str
    frames: tuple[str, ...]
    units: tuple[WorkUnit, ...]

    def to_dict(self) -> dict[str, object]:
        return {
            "scene": self.scene,
            "script": self.script,
            "frames": list(self.frames),
            "units": [unit.to_dict() for unit in self.units],
        }


@dataclass(frozen=True, kw_only=True)
class WorkRecord:
    """What a run was given to do, recorded in ``results.json`` so shards can be merged.

    ``plan`` is the whole suite's units (every shard plans the same), ``units``
    the keys this run rendered, ``failures`` the scripts it reported as not
    loading, ``goldens_sha256`` a digest of the golden manifests it checked
    against, and ``out`` the output folder its evidence paths start with.
    """

    shard: Shard | None
    out: str
    goldens_sha256: str
    plan: tuple[PlannedScene, ...]
    units: tuple[str, ...]
    failures: tuple[str, ...]

    def to_dict(self) -> dict[str, object]:
        return {
            "shard": None if self.shard is None else str(self.shard),
            "out": self.out,
            "goldens_sha256": self.goldens_sha256,
            "plan": [scene.to_dict() for scene in self.plan],
            "units": list(self.units),
            "failures": list(self.failures),
        }


def goldens_digest(store: GoldenStore, scenes: Sequence[str]) -> str:
    """SHA-256 over each scene's name and the bytes of its manifest (absent: empty), then
    over each backend variant of it that exists (``@backend/scene``, :mod:`harness.store.variants`),
    so shards judged against different variants do not pass for one run."""
    variants = sorted(p.name for p in store.root.glob(f"{VARIANT_PREFIX}*") if p.is_dir())
    digest = hashlib.sha256()
    for scene in sorted(scenes):
        digest.update(json.dumps([scene, _manifest_sha256(store.root / scene)]).encode())
        for variant in variants:
            folder = store.root / variant / scene
            if folder.is_dir():
                entry = [f"{variant}/{scene}", _manifest_sha256(folder)]
                digest.update(json.dumps(entry).encode())
    return digest.hexdigest()


def _manifest_sha256(folder: Path) -> str:
    try:
        data = (folder / MANIFEST).read_bytes()
    except OSError:
        data = b""
    return hashlib.sha256(data).hexdigest()

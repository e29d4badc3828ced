"""What a run was given to do: work units, shards and the record of both in ``results.json``.

In: a run's work units (:mod:`harness.run.units` finds them) and ``--shard K/N``; out:
:class:`WorkUnit`, :class:`Shard` with its deterministic, balanced part of the units
(:func:`assign`), and :class:`WorkRecord`, what ``results.json`` records of a run's work.
These records need nothing from the results above them, which record them.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from harness.errors import UsageError

__all__ = ["PlannedScene", "Shard", "WorkRecord", "WorkUnit", "assign"]


@dataclass(frozen=True, kw_only=True)
class WorkUnit:
    """Frames of one scene that must render together, in declared order."""

    scene: str
    frames: tuple[str, ...]
    renders: int  # images rendered: one per representation of each frame

    @property
    def key(self) -> str:
        """``scene/first-frame``: unique in a suite, the same on every machine."""
        return f"{self.scene}/{self.frames[0]}"

    def to_dict(self) -> dict[str, object]:
        return {"scene": self.scene, "frames": list(self.frames), "renders": self.renders}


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

"""harness.run.shard: a deterministic, balanced split of work units."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from harness.errors import UsageError
from harness.results.work import Shard, WorkUnit, assign
from harness.run.shard import goldens_digest
from harness.store.golden import MANIFEST, GoldenStore


def units(renders: list[int]) -> list[WorkUnit]:
    return [
        WorkUnit(scene=f"s{i % 3}", frames=(f"f{i:02d}",), renders=r) for i, r in enumerate(renders)
    ]


def test_every_unit_lands_in_exactly_one_shard_and_loads_stay_close() -> None:
    work = units([4, 4, 5, 12, 3, 3, 3, 20, 4, 4, 5, 5, 1])
    for total in (1, 2, 3, 5):
        shards = assign(work, total)
        keys = [u.key for shard in shards for u in shard]
        assert sorted(keys) == sorted(u.key for u in work)
        loads = [sum(u.renders for u in shard) for shard in shards]
        assert max(loads) - min(loads) <= max(u.renders for u in work)


def test_the_split_depends_only_on_the_units_not_their_order() -> None:
    work = units([4, 4, 5, 12, 3, 3, 3, 20, 4])
    forward = [[u.key for u in s] for s in assign(work, 3)]
    backward = [[u.key for u in s] for s in assign(list(reversed(work)), 3)]
    assert [sorted(s) for s in forward] == [sorted(s) for s in backward]


def test_largest_first_to_the_least_loaded_shard() -> None:
    # 20 -> shard 1; 12 -> 2; 5 -> 2 (12 < 20); 4 -> 2 (17 < 20); 4 -> 1 (21 > 20)...
    shards = assign(units([20, 12, 5, 4, 4]), 2)
    assert [[u.renders for u in s] for s in shards] == [[20, 4], [12, 5, 4]]


def test_a_shard_selects_its_units_in_declared_order() -> None:
    # by key among equals: s0/f03 (9) -> 1, s1/f01 (9) -> 2, s0/f00 (1) -> 1, s2/f02 (1) -> 2
    work = units([1, 9, 1, 9])
    assert [u.key for u in Shard.parse("1/2").select(work)] == ["s0/f00", "s0/f03"]
    assert [u.key for u in Shard.parse("2/2").select(work)] == ["s1/f01", "s2/f02"]


@pytest.mark.parametrize("text", ["0/2", "3/2", "1", "a/b", "1/0", "-1/2"])
def test_a_bad_shard_is_a_usage_error(text: str) -> None:
    with pytest.raises(UsageError, match="expected K/N"):
        Shard.parse(text)


def test_the_goldens_digest_covers_each_scene_s_variants_and_nothing_else(tmp_path: Path) -> None:
    store = GoldenStore(tmp_path)
    (tmp_path / "spin").mkdir()
    (tmp_path / "spin" / MANIFEST).write_text('{"scene": "spin"}')
    shared_only = goldens_digest(store, ["spin"])
    legacy = hashlib.sha256(
        json.dumps(["spin", hashlib.sha256(b'{"scene": "spin"}').hexdigest()]).encode()
    ).hexdigest()
    assert shared_only == legacy  # a tree without variants digests as it always did
    (tmp_path / "@egl" / "other").mkdir(parents=True)
    (tmp_path / "@egl" / "other" / MANIFEST).write_text("{}")
    (tmp_path / "spin" / "notes.txt").write_text("not a manifest")
    assert goldens_digest(store, ["spin"]) == shared_only  # another scene's variant, a stray
    (tmp_path / "@egl" / "spin").mkdir()
    (tmp_path / "@egl" / "spin" / MANIFEST).write_text('{"scene": "spin", "egl": 1}')
    with_variant = goldens_digest(store, ["spin"])
    assert with_variant != shared_only
    (tmp_path / "@egl" / "spin" / MANIFEST).write_text('{"scene": "spin", "egl": 2}')
    assert goldens_digest(store, ["spin"]) not in (shared_only, with_variant)

"""``harness merge``: the out folders of a sharded ``check`` become one run (and, for the
pytest plugin, the folders of an update its xdist workers split by scene).

In: the shards' folders, each ``results.json`` with its work record
(:class:`~harness.results.work.WorkRecord`); out: the ``results.json`` one unsharded
``check`` would have written, plus ``shards``, with the evidence copied in and the report
built, or a :class:`MergeError` (exit 2) when the shards do not make up one run.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.errors import HarnessError
from harness.files.atomic import write_text_atomically
from harness.files.out_folder import MARKER
from harness.results.model import FAILING, check_summary, tally
from harness.store.orphans import orphan_order

RESULTS = "results.json"


class MergeError(HarnessError):
    """The shards cannot be merged into one run (exit status 2)."""


@dataclass(frozen=True, kw_only=True)
class ShardRun:
    folder: Path
    document: dict[str, Any]

    @property
    def work(self) -> dict[str, Any]:
        work: dict[str, Any] = self.document["work"]
        return work

    @property
    def label(self) -> str:
        return f"{self.folder} (shard {self.work['shard'] or 'all'})"


def read_shard(folder: Path, command: str = "check") -> ShardRun:
    """``folder``'s results (:func:`~harness.results.reader.read_results_document`), which
    must be those of ``command``."""
    from harness.results.reader import ResultsInvalid, read_results_document

    path = folder / RESULTS
    if not os.path.lexists(path):  # false for a path that cannot be, too (a name too long)
        hint = f"is {folder} the --out folder of a {command}?"
        raise MergeError(f"{path}: not found; {hint}")
    try:
        document = read_results_document(path)
    except ResultsInvalid as exc:
        raise MergeError(str(exc)) from None
    if document["command"] != command:
        raise MergeError(f"{path}: not the results of harness {command}")
    if document.get("work") is None:
        raise MergeError(f"{path}: records no work (written by an older harness?)")
    return ShardRun(folder=folder, document=document)


def merge(
    folders: Sequence[Path],
    out: Path,
    *,
    partial: bool = False,
    command: str = "check",
    goldens_sha256: str | None = None,
) -> dict[str, Any]:
    """The merged ``results.json`` document of ``folders``; ``out`` is where it will live.

    ``partial`` accepts units that no folder ran (a pytest session stopped
    early): they are left out, and so are scenes none of whose units ran.
    ``command`` ``"update"`` merges the folders of one update split by
    scene (pytest-xdist's workers, :mod:`harness.pytest_plugin.plugin`): each
    wrote the goldens of its own scenes, so their digests differ by design,
    and ``goldens_sha256``, the digest of the goldens once all have landed,
    is recorded instead.
    """
    shards = [read_shard(folder, command) for folder in folders]
    first = shards[0]
    for shard in shards[1:]:
        if shard.work["plan"] != first.work["plan"]:
            raise MergeError(f"{shard.label} and {first.label} planned different work")
        if command == "check" and shard.work["goldens_sha256"] != first.work["goldens_sha256"]:
            raise MergeError(
                f"{shard.label} and {first.label} were checked against different goldens"
            )
    _only_own_frames(shards, first.work["plan"])
    owner: dict[str, ShardRun] = {}
    for shard in shards:
        for key in [*shard.work["units"], *(f"script {n}" for n in shard.work["failures"])]:
            if key in owner:
                raise MergeError(f"{shard.label} and {owner[key].label} both checked {key}")
            owner[key] = shard
    planned = [u for s in first.work["plan"] for u in s["units"]]
    keys = [f"{u['scene']}/{u['frames'][0]}" for u in planned]
    missing = [key for key in keys if key not in owner]
    if missing and not partial:
        shown = ", ".join(missing[:3]) + (", …" if len(missing) > 3 else "")
        raise MergeError(
            f"missing work: {len(missing)} of {len(keys)} units ({shown}) are in no shard"
        )
    scenes = [_moved(s, shard, out) for shard in shards for s in shard.document["scenes"]]
    failures = [s for s in scenes if not s["frames"] and s["error"]]
    failures = [
        s for s in failures if s["scene"] in {n for sh in shards for n in sh.work["failures"]}
    ]
    parts = {
        p["scene"]: [s for s in scenes if s["scene"] == p["scene"]] for p in first.work["plan"]
    }
    merged_scenes = failures + [
        _merge_scene(planned_scene, parts[planned_scene["scene"]])
        for planned_scene in first.work["plan"]
        if parts[planned_scene["scene"]]
    ]
    frames = [f["status"] for s in merged_scenes for f in s["frames"]]
    checks = [c["status"] for s in merged_scenes for c in s["checks"]]
    orphans = sorted((o for sh in shards for o in sh.document.get("orphans", ())), key=orphan_order)
    allowed = all(sh.document.get("orphans_allowed", False) for sh in shards)
    failed = any(s["status"] != "pass" for s in merged_scenes) or (orphans and not allowed)
    exit_code = 1 if failed else 0
    provenance = next((s.document["provenance"] for s in shards if s.document["provenance"]), None)
    work = {
        "shard": None,
        "out": str(out),
        "goldens_sha256": goldens_sha256 or first.work["goldens_sha256"],
        "plan": first.work["plan"],
        "units": [key for key in keys if key in owner],
        "failures": [n for sh in shards for n in sh.work["failures"]],
    }
    return {
        "schema": first.document["schema"],
        "command": command,
        "exit_code": exit_code,
        "summary": tally(frames, checks, [bool(s["error"]) for s in merged_scenes]),
        "provenance": provenance,
        "scenes": merged_scenes,
        "work": work,
        "orphans": orphans,
        "orphans_allowed": allowed,
        "shards": [
            {
                "folder": str(s.folder),
                "shard": s.work["shard"],
                "exit_code": s.document["exit_code"],
                "provenance": s.document["provenance"],
            }
            for s in shards
        ],
    }


def _only_own_frames(shards: Sequence[ShardRun], plan: list[dict[str, Any]]) -> None:
    """Every frame a shard judged, or compared in a check, is in one of the plan's units
    that the shard says it ran (a check's frames are in one unit: :mod:`harness.run.units`)."""
    units = {f"{u['scene']}/{u['frames'][0]}": u for scene in plan for u in scene["units"]}
    for shard in shards:
        ran = [units[key] for key in shard.work["units"] if key in units]
        own = {(unit["scene"], frame) for unit in ran for frame in unit["frames"]}
        for scene in shard.document["scenes"]:
            named = [frame["frame"] for frame in scene["frames"]] + [
                check[side].partition(":")[0]
                for check in scene["checks"]
                for side in ("first", "second")
            ]
            stray = [name for name in named if (scene["scene"], name) not in own]
            if stray:
                raise MergeError(
                    f"{shard.label}: {scene['scene']}/{stray[0]} is in none of the units it ran"
                )


def _merge_scene(planned: dict[str, Any], parts: list[dict[str, Any]]) -> dict[str, Any]:
    """One scene from its shards' parts, in the order one ``check`` gives it (see
    :func:`harness.run.units.reassemble`)."""
    order = {name: index for index, name in enumerate(planned["frames"])}

    def due_at(check: dict[str, Any]) -> int:
        return max(order[check[side].partition(":")[0]] for side in ("first", "second"))

    frames = sorted((f for p in parts for f in p["frames"]), key=lambda f: order[f["frame"]])
    checks = sorted((c for p in parts for c in p["checks"]), key=due_at)
    error = "; ".join(dict.fromkeys(p["error"] for p in parts if p["error"]))
    failing = {str(status) for status in FAILING}
    failed = any(r["status"] in failing for r in [*frames, *checks])
    return {
        **parts[0],
        "script": planned["script"],
        "status": "error" if error else ("fail" if failed else "pass"),
        "error": error,
        "notes": list(dict.fromkeys(n for p in parts for n in p["notes"])),
        "frames": frames,
        "checks": checks,
    }


def _moved(scene: dict[str, Any], shard: ShardRun, out: Path) -> dict[str, Any]:
    """A scene of ``shard`` with its evidence paths, and the ``accept --from`` commands that
    read them, pointing into ``out``."""
    old = shard.work["out"].rstrip("/")
    old_from, new_from = f"--from {shlex.quote(old)} ", f"--from {shlex.quote(str(out))} "

    def move(record: dict[str, Any]) -> dict[str, Any]:
        evidence = {
            k: (f"{out}{v[len(old) :]}" if isinstance(v, str) and v.startswith(old + "/") else v)
            for k, v in record["evidence"].items()
        }
        moved = {**record, "evidence": evidence}
        if isinstance(record.get("accept_command"), str):
            moved["accept_command"] = record["accept_command"].replace(old_from, new_from)
        return moved

    return {
        **scene,
        "frames": [move(f) for f in scene["frames"]],
        "checks": [move(c) for c in scene["checks"]],
    }


def copy_evidence(folders: Sequence[Path], out: Path) -> int:
    """Copy every shard's evidence files into ``out``; returns how many."""
    copied = 0
    for folder in folders:
        for path in sorted(folder.rglob("*")):
            relative = path.relative_to(folder)
            if not path.is_file() or relative.parts[0] in (RESULTS, MARKER):
                continue
            if len(relative.parts) == 1:
                continue  # the shard's own report and summaries, rebuilt here
            target = out / relative
            if target.exists():
                raise MergeError(f"{path}: {target} already came from another shard")
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target)
            copied += 1
    return copied


def write_merged(document: dict[str, Any], out: Path) -> Path:
    path = out / RESULTS
    write_text_atomically(path, json.dumps(document, indent=2) + "\n")
    return path


def summary(document: dict[str, Any]) -> str:
    return check_summary("merge", document["summary"], orphans=len(document.get("orphans", ())))

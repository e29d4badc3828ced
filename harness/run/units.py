"""Work units: a scene's frames split into groups that no check crosses.

In: a scene; out: its units (:class:`~harness.results.work.WorkUnit`), each the smallest
piece of work that can be rendered and judged on its own (a check between two frames
keeps them in one unit), :func:`sub_scene` to run a unit through the ordinary runner,
and :func:`reassemble`, which turns the units' results back into exactly the
:class:`~harness.results.model.SceneResult` of the whole scene.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace

from harness.results.model import CheckResult, SceneResult
from harness.results.work import WorkUnit
from harness.scene.scene import Scene


def split_scene(scene: Scene) -> tuple[WorkUnit, ...]:
    """The scene's work units, ordered by their first frame."""
    names = [frame.name for frame in scene.frames]
    parent = {name: name for name in names}

    def root(name: str) -> str:
        while parent[name] != name:
            parent[name] = parent[parent[name]]
            name = parent[name]
        return name

    for check in scene.resolved_checks:
        a, b = root(check.first.frame), root(check.second.frame)
        if a != b:
            parent[max(a, b, key=names.index)] = min(a, b, key=names.index)
    groups: dict[str, list[str]] = {}
    for name in names:
        groups.setdefault(root(name), []).append(name)
    renders = {frame.name: len(frame.representations) for frame in scene.frames}
    return tuple(
        WorkUnit(scene=scene.name, frames=tuple(group), renders=sum(renders[n] for n in group))
        for group in groups.values()
    )


def sub_scene(scene: Scene, frames: Iterable[str]) -> Scene:
    """``scene`` with only ``frames`` (declared order kept) and the checks among them."""
    wanted = set(frames)
    checks = [
        check
        for check, resolved in zip(scene.checks or (), scene.resolved_checks, strict=True)
        if {resolved.first.frame, resolved.second.frame} <= wanted
    ]
    return replace(scene, frames=[f for f in scene.frames if f.name in wanted], checks=checks)


def reassemble(scene: Scene, script: str, parts: Sequence[SceneResult]) -> SceneResult:
    """One scene's result from the results of its units' sub-scenes.

    Every check of a unit is due at a frame of that unit, and a unit evaluates
    its checks in the whole scene's order, so a stable sort of all checks by
    the declared position of their later frame gives the whole scene's order.
    """
    order = {frame.name: index for index, frame in enumerate(scene.frames)}

    def due_at(check: CheckResult) -> int:
        return max(order[check.first.frame], order[check.second.frame])

    frames = sorted((f for part in parts for f in part.frames), key=lambda f: order[f.frame])
    checks = sorted((c for part in parts for c in part.checks), key=due_at)
    return SceneResult(
        scene=scene.name,
        script=script,
        frames=tuple(frames),
        checks=tuple(checks),
        error="; ".join(dict.fromkeys(p.error for p in parts if p.error)),
        notes=tuple(dict.fromkeys(note for part in parts for note in part.notes)),
        description=scene.description,
        exempt=dict(scene.exempt),
        agreement_exempt=dict(scene.agreement_exempt),
        declared=sum(part.declared for part in parts),
    )

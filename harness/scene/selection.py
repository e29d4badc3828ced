"""Which scenes and frames a command works on: ``SCENE`` or ``SCENE/FRAME`` words.

``update`` and ``accept`` take both forms; a scene named on its own means all
of its frames, whatever else names some of them.  A frame may be a shell-style
pattern (``tumble/aa*``, ``spin/inside_0[34]?``), which :meth:`Selection.expanded`
turns into the frames it matches.  :func:`needed_part` is what
``update SCENE/FRAME`` renders: the frames named, the frames their checks
compare them with, and those checks.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from fnmatch import fnmatchcase

from harness.errors import UsageError
from harness.scene.scene import Check, Scene


@dataclass(frozen=True, kw_only=True)
class Selection:
    """Scene names in the order given; for each, the frames named (``None``: every frame)."""

    frames: dict[str, frozenset[str] | None]

    @classmethod
    def parse(cls, words: Iterable[str]) -> Selection:
        frames: dict[str, frozenset[str] | None] = {}
        for word in words:
            scene, slash, frame = word.partition("/")
            if not scene or (slash and not frame) or "/" in frame:
                raise UsageError(f"{word!r}: expected SCENE or SCENE/FRAME")
            if not slash:
                frames[scene] = None
            elif scene not in frames or frames[scene] is not None:
                frames[scene] = (frames.get(scene) or frozenset()) | {frame}
        return cls(frames=frames)

    @property
    def scenes(self) -> list[str]:
        return list(self.frames)

    def includes(self, scene: str, frame: str) -> bool:
        """Whether ``scene/frame`` is selected (everything is, when nothing was named)."""
        if not self.frames:
            return True
        if scene not in self.frames:
            return False
        named = self.frames[scene]
        return named is None or frame in named

    def named(self, scene: str) -> frozenset[str] | None:
        """The frames named in ``scene``; ``None`` when the whole scene is selected."""
        return self.frames.get(scene)

    def expanded(self, known: Mapping[str, Sequence[str]]) -> Selection:
        """This selection with each frame pattern replaced by the frames of ``known``
        (scene → its frames) that it matches; a pattern that matches none, or a frame
        name the scene does not have, is a usage error listing the frames it has."""
        frames: dict[str, frozenset[str] | None] = {}
        for scene, named in self.frames.items():
            if named is None or scene not in known:
                frames[scene] = named
                continue
            found: set[str] = set()
            for word in sorted(named):
                if _is_pattern(word):
                    matches = {f for f in known[scene] if fnmatchcase(f, word)}
                    if not matches:
                        raise UsageError(
                            f"{scene}/{word}: matches no frame of {scene!r}; "
                            f"its frames: {', '.join(known[scene])}"
                        )
                    found |= matches
                else:
                    found.add(word)
            frames[scene] = frozenset(found)
        expanded = Selection(frames=frames)
        for scene in frames:
            if scene in known:
                expanded.check_frames_exist(scene, known[scene])
        return expanded

    def check_frames_exist(self, scene: str, known: Sequence[str]) -> None:
        """A frame named that ``scene`` does not have is a usage error listing those it has."""
        unknown = sorted((self.named(scene) or frozenset()) - set(known))
        if unknown:
            raise UsageError(
                f"scene {scene!r} has no frame {', '.join(map(repr, unknown))}; "
                f"its frames: {', '.join(known)}"
            )


def needed_part(scene: Scene, frames: frozenset[str]) -> Scene:
    """``scene`` cut down to ``frames``, the checks that involve them, and their partners.

    The frames keep the scene's order; every check that names one of
    ``frames`` is kept, whatever its other image.  The part holds exactly
    those checks: a partner's own agreements are not added back, and the
    scene's exemptions stay valid though they may name frames left out.
    """
    checks = [
        Check(str(c.first), str(c.second), c.expect)
        for c in scene.resolved_checks
        if c.first.frame in frames or c.second.frame in frames
    ]
    needed = set(frames) | {name for c in checks for name in (c.first, c.second)}
    needed = {name.partition(":")[0] for name in needed}
    return replace(scene, frames=[f for f in scene.frames if f.name in needed], checks=checks)


def _is_pattern(word: str) -> bool:
    return any(c in word for c in "*?[")

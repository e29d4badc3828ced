"""What a scene script declares: its name, frames, tolerance and which images must agree.

A scene script in ``scenes/`` is a short Python file that assigns ``SCENE``::

    from harness.frames import Pose
    from harness.rotations import AxisAngle
    from harness.scene import Scene

    SCENE = Scene(
        name="spin",
        frames=[Pose(name=f"deg{a:03d}", rotation=AxisAngle(axis=(1, 2, 0.5), angle=a),
                     pivot=(0.3, -0.2, 0.1)) for a in range(0, 360, 15)],
    )

Images are named ``"frame"`` (the frame's primary representation) or
``"frame:representation"``.  A :class:`Check` pairs two images and says what
is expected of them: :func:`agree` (within the scene's ``agreement``
tolerance), :func:`differ` (they must not agree), or :func:`measure` (report
how far apart they are, judge nothing).  Without ``checks``, every
representation of every frame must agree with the frame's primary one.
``exempt`` names frames the audit (:mod:`harness.judge.audit`) lets through, each
with the reason why.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from harness.errors import SceneError
from harness.scene.frames import Frame
from harness.scene.names import check_name
from harness.scene.tolerance import Tolerance

__all__ = [
    "Check",
    "Expect",
    "ImageRef",
    "Scene",
    "agree",
    "differ",
    "every_representation_agrees",
    "measure",
]

DEFAULT_SIZE = (256, 256)
MIN_SIDE, MAX_SIDE = 16, 4096  # pixels; OpenGL guarantees no more, and goldens stay small


class Expect(StrEnum):
    AGREE = "agree"
    DIFFER = "differ"
    MEASURE = "measure"


@dataclass(frozen=True, order=True)
class ImageRef:
    """One rendered image: a frame and one of its representations."""

    frame: str
    representation: str

    def __str__(self) -> str:
        return f"{self.frame}:{self.representation}"


@dataclass(frozen=True)
class Check:
    """Two images and what is expected of them."""

    first: str
    second: str
    expect: Expect


def agree(first: str, second: str) -> Check:
    """``first`` and ``second`` must render alike, within the scene's agreement tolerance."""
    return Check(first, second, Expect.AGREE)


def differ(first: str, second: str) -> Check:
    """``first`` and ``second`` must not render alike."""
    return Check(first, second, Expect.DIFFER)


def measure(first: str, second: str) -> Check:
    """Report how far ``first`` and ``second`` are apart; no verdict."""
    return Check(first, second, Expect.MEASURE)


def every_representation_agrees(frames: Iterable[Frame]) -> list[Check]:
    """The default checks: each representation of each frame agrees with its primary one."""
    return [
        agree(frame.name, f"{frame.name}:{representation}")
        for frame in frames
        for representation in frame.representations[1:]
    ]


@dataclass(frozen=True, kw_only=True)
class ResolvedCheck:
    """A :class:`Check` with both images looked up in the scene."""

    first: ImageRef
    second: ImageRef
    expect: Expect

    @property
    def label(self) -> str:
        return f"{self.first} {self.expect} {self.second}"


@dataclass(frozen=True, kw_only=True)
class Scene:
    """A named set of frames, how strictly they are judged, and what must agree."""

    name: str
    frames: Sequence[Frame]
    tolerance: Tolerance = field(default_factory=Tolerance)
    agreement: Tolerance | None = None
    checks: Sequence[Check] | None = None
    size: tuple[int, int] = DEFAULT_SIZE
    description: str = ""
    exempt: Mapping[str, str] = field(default_factory=dict, hash=False)  # a dict: not hashed
    resolved_checks: tuple[ResolvedCheck, ...] = field(init=False, repr=False, compare=False)
    _by_name: Mapping[str, Frame] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        check_name("scene", self.name)
        object.__setattr__(self, "frames", tuple(self.frames))
        if not self.frames:
            raise SceneError(f"scene {self.name!r}: has no frames")
        seen: set[str] = set()
        for frame in self.frames:
            try:
                check_name("frame", frame.name)
            except SceneError as exc:
                raise SceneError(f"scene {self.name!r}: {exc}") from None
            if frame.name in seen:
                raise SceneError(f"scene {self.name!r}: frame {frame.name!r} is declared twice")
            seen.add(frame.name)
        width, height = self.size
        if not all(isinstance(n, int) and MIN_SIDE <= n <= MAX_SIDE for n in (width, height)):
            raise SceneError(
                f"scene {self.name!r}: size must be two integers from {MIN_SIDE} to {MAX_SIDE}, "
                f"got {self.size!r}"
            )
        object.__setattr__(self, "_by_name", {frame.name: frame for frame in self.frames})
        self._check_exemptions(seen)
        checks = every_representation_agrees(self.frames) if self.checks is None else self.checks
        object.__setattr__(self, "checks", tuple(checks))
        object.__setattr__(self, "resolved_checks", tuple(self._resolve(c) for c in checks))

    @property
    def agreement_tolerance(self) -> Tolerance:
        return self.agreement if self.agreement is not None else self.tolerance

    def frame(self, name: str) -> Frame:
        """The frame called ``name`` (a lookup, not a search: scenes may hold thousands)."""
        return self._by_name[name]

    def _check_exemptions(self, frames: set[str]) -> None:
        """``exempt`` names frames of this scene, each with a reason
        (see :mod:`harness.judge.audit`)."""
        object.__setattr__(self, "exempt", dict(self.exempt))
        for frame, reason in self.exempt.items():
            if frame not in frames:
                raise SceneError(f"scene {self.name!r}: exempt names unknown frame {frame!r}")
            if not isinstance(reason, str) or not reason.strip():
                raise SceneError(
                    f"scene {self.name!r}: exempt[{frame!r}] needs a reason, got {reason!r}"
                )

    def _resolve(self, check: Check) -> ResolvedCheck:
        return ResolvedCheck(
            first=self._image(check.first), second=self._image(check.second), expect=check.expect
        )

    def _image(self, text: str) -> ImageRef:
        frame_name, _, representation = text.partition(":")
        try:
            frame = self.frame(frame_name)
        except KeyError:
            raise SceneError(
                f"scene {self.name!r}: check names unknown frame {frame_name!r} in {text!r}"
            ) from None
        if not representation:
            representation = frame.representations[0]
        if representation not in frame.representations:
            raise SceneError(
                f"scene {self.name!r}: frame {frame_name!r} has no representation "
                f"{representation!r}; it has {', '.join(frame.representations)}"
            )
        return ImageRef(frame_name, representation)

"""What a scene script declares: its name, frames, tolerance and which images must agree.

A scene script in ``scenes/`` assigns a :class:`Scene` to ``SCENE``, importing
these names from :mod:`harness.scene` (whose docstring shows one).  Images are
named ``"frame"`` (the frame's primary representation) or
``"frame:representation"``.  A :class:`Check` pairs two images and says what is
expected of them (:func:`agree`, :func:`differ`, :func:`measure`); how a scene's
checks join the default agreements is told at :class:`Scene`.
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
    """What a :class:`Check` expects of its two images."""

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
    """Two images and what is expected of them; made by :func:`agree`, :func:`differ`
    and :func:`measure`.

    Parameters
    ----------
    first, second : str
        The images, each ``"frame"`` (its primary representation) or
        ``"frame:representation"``; the :class:`Scene` that holds the check
        looks them up.
    expect : Expect
        What is expected of the pair.
    """

    first: str
    second: str
    expect: Expect


def agree(first: str, second: str) -> Check:
    """``first`` and ``second`` must render alike, within the scene's agreement tolerance.

    Parameters
    ----------
    first, second : str
        The images, each ``"frame"`` or ``"frame:representation"``.

    Returns
    -------
    check : Check
        A :class:`Scene` whose frames do not have these images raises
        :class:`~harness.errors.SceneError`.
    """
    return Check(first, second, Expect.AGREE)


def differ(first: str, second: str) -> Check:
    """``first`` and ``second`` must not render alike (within the agreement tolerance).

    Parameters
    ----------
    first, second : str
        The images, each ``"frame"`` or ``"frame:representation"``.

    Returns
    -------
    check : Check
        A :class:`Scene` whose frames do not have these images raises
        :class:`~harness.errors.SceneError`.
    """
    return Check(first, second, Expect.DIFFER)


def measure(first: str, second: str) -> Check:
    """Report how far ``first`` and ``second`` are apart; no verdict.

    Parameters
    ----------
    first, second : str
        The images, each ``"frame"`` or ``"frame:representation"``.

    Returns
    -------
    check : Check
        A :class:`Scene` whose frames do not have these images raises
        :class:`~harness.errors.SceneError`.
    """
    return Check(first, second, Expect.MEASURE)


def every_representation_agrees(frames: Iterable[Frame]) -> list[Check]:
    """The default checks: each representation of each frame agrees with its primary one.

    Parameters
    ----------
    frames : iterable of Frame

    Returns
    -------
    checks : list of Check
        ``agree("f", "f:r")`` for each frame ``f``, in order, and each of its
        representations ``r`` after the primary one, in order.
    """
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
    """A named set of frames, how strictly they are judged, and what must agree.

    Parameters
    ----------
    name : str
        The scene's name, also its folder under ``golden/``
        (:func:`~harness.scene.names.check_name` says which names are allowed).
    frames : sequence of Frame
        At least one; each frame's name is unique in the scene.
    tolerance : Tolerance, default Tolerance()
        How far a frame's primary image may be from its golden.
    agreement : Tolerance or None, default None
        How far two images of an :func:`agree` or :func:`differ` check may be
        apart and still agree; ``None``: ``tolerance``.
    checks : sequence of Check or None, default None
        The scene's own checks, added to the default agreements (see Notes).
    size : tuple of int, default (256, 256)
        ``(width, height)`` in pixels, each from 16 to 4096.
    description : str, default ""
        Free text; ``harness list`` shows its first line, and the scene's
        results record it.
    exempt : mapping of str to str, default {}
        Frames the audit (:mod:`harness.judge.audit`) lets through, each with
        the reason why.
    agreement_exempt : mapping of str to str, default {}
        Frames whose representations need not agree with their primary one,
        each with the reason why; the scene's ``checks`` still apply to them.

    Attributes
    ----------
    checks : tuple of Check
        After construction, every check the scene evaluates: the default
        agreements left, then the scene's own.

    Raises
    ------
    SceneError
        If a scene or frame name is not allowed, there are no frames, a frame
        name is declared twice, ``size`` is out of range, an exemption names
        an unknown frame or gives no reason, or a check names an image that
        no frame has.

    Notes
    -----
    **The default agreement is always there.**  Every representation of every
    frame must agree with the frame's primary one
    (:func:`every_representation_agrees`), and a scene's ``checks`` add to that:
    ``checks=[differ("a", "b")]`` keeps every agreement and adds one check.  A
    check that names the same two images as a default agreement (in either
    order) replaces that one agreement, and only it: ``measure("t", "t:nlerp")``
    measures the pair instead of requiring it to agree, and listing the
    defaults themselves (``[*every_representation_agrees(frames), ...]``)
    changes nothing.  The default checks come first, in frame order, then the
    scene's own, in the order given.

    ``exempt`` and ``agreement_exempt`` are recorded in the frame's manifest
    entry (its ``audit`` record) and shown by ``harness list --frames``.
    """

    name: str
    frames: Sequence[Frame]
    tolerance: Tolerance = field(default_factory=Tolerance)
    agreement: Tolerance | None = None
    checks: Sequence[Check] | None = None
    size: tuple[int, int] = DEFAULT_SIZE
    description: str = ""
    exempt: Mapping[str, str] = field(default_factory=dict, hash=False)  # a dict: not hashed
    agreement_exempt: Mapping[str, str] = field(default_factory=dict, hash=False)
    #: The frames of the scene as its script declared them, set by the scene itself.  A part
    #: of it (:func:`dataclasses.replace` with some frames and the checks among them, as
    #: ``update SCENE/FRAME`` and the work units make) keeps them: its checks are complete as
    #: given (no default is added again), and its exemptions may name frames it left out.
    _declared: tuple[str, ...] = field(default=(), repr=False, compare=False)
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
        part = bool(self._declared)
        if not part:
            object.__setattr__(self, "_declared", tuple(frame.name for frame in self.frames))
        elif not seen <= set(self._declared):
            raise SceneError(f"scene {self.name!r}: a part of it holds frames it does not declare")
        declared = set(self._declared)
        object.__setattr__(self, "exempt", self._reasons("exempt", self.exempt, declared))
        object.__setattr__(
            self,
            "agreement_exempt",
            self._reasons("agreement_exempt", self.agreement_exempt, declared),
        )
        own = [(check, self._resolve(check)) for check in self.checks or ()]
        if not part:
            own = self._defaults(own) + own
        object.__setattr__(self, "checks", tuple(check for check, _ in own))
        object.__setattr__(self, "resolved_checks", tuple(resolved for _, resolved in own))

    @property
    def agreement_tolerance(self) -> Tolerance:
        """``agreement``, or else ``tolerance``: what :func:`agree` and :func:`differ` use."""
        return self.agreement if self.agreement is not None else self.tolerance

    def frame(self, name: str) -> Frame:
        """The frame called ``name`` (a lookup, not a search: scenes may hold thousands).

        Parameters
        ----------
        name : str

        Returns
        -------
        frame : Frame

        Raises
        ------
        KeyError
            If the scene has no frame called ``name``.
        """
        return self._by_name[name]

    def _reasons(self, argument: str, given: object, frames: set[str]) -> dict[str, str]:
        """``exempt`` or ``agreement_exempt``: frames of this scene, each with a reason."""
        if not isinstance(given, Mapping):
            raise SceneError(
                f"scene {self.name!r}: {argument} must map frame names to reasons, "
                f"got {type(given).__name__}"
            )
        reasons = dict(given)
        for frame, reason in reasons.items():
            if frame not in frames:
                raise SceneError(f"scene {self.name!r}: {argument} names unknown frame {frame!r}")
            if not isinstance(reason, str) or not reason.strip():
                raise SceneError(
                    f"scene {self.name!r}: {argument}[{frame!r}] needs a reason, got {reason!r}"
                )
        return reasons

    def _defaults(
        self, own: list[tuple[Check, ResolvedCheck]]
    ) -> list[tuple[Check, ResolvedCheck]]:
        """The default agreements the scene's own checks leave to add: not those of a frame
        in ``agreement_exempt``, nor those whose two images a check of the scene names."""
        named = {frozenset((resolved.first, resolved.second)) for _, resolved in own}
        defaults = [
            (check, self._resolve(check)) for check in every_representation_agrees(self.frames)
        ]
        return [
            (check, resolved)
            for check, resolved in defaults
            if resolved.first.frame not in self.agreement_exempt
            and frozenset((resolved.first, resolved.second)) not in named
        ]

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

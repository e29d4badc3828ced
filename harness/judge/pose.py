"""The pose of the cube, read back from a rendered frame's colour and depth.

:func:`read_pose` gives a :class:`ReadPose`: the faces seen, and the rotation and centre
where the frame determines them (what it cannot tell is stated, never guessed);
:func:`pose_difference` the turn and shift between two poses; :func:`agreement` how far a
read pose is from a known one (the audit's pose check, :mod:`harness.judge.audit`).
Conventions: world coordinates of :mod:`harness.render.stage`; a rotation, a
:class:`~harness.geometry.quaternion.Quaternion` with w ≥ 0, takes the cube's model axes
to the world as its 4×4 transform does; faces are named by model normal, ``"+x"`` … ``"-z"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from harness.geometry.quaternion import Quaternion
from harness.geometry.types import FloatArray
from harness.render import stage

__all__ = [
    "AGREEMENT",
    "AXIS_MIN_DEG",
    "CENTRE_ATOL",
    "STAGE_CAMERA",
    "Agreement",
    "Camera",
    "CubePose",
    "FaceFit",
    "PoseDifference",
    "PoseTolerance",
    "ReadPose",
    "agreement",
    "cube_pose",
    "pose_difference",
    "read_pose",
    "stage_camera",
]

#: A turn smaller than this has no axis worth stating: a frame's rotation is
#: read to about 1e-4°, so at this angle the axis is good to about half a degree.
AXIS_MIN_DEG = 0.01
#: The centre counts as determined when every component is known within this.
CENTRE_ATOL = 1e-4
#: A face is fitted when at least this many of its pixels are interior.
MIN_FACE_PIXELS = 30
#: Interior pixels: those at least this many pixels (8-neighbourhood) from any other label.
ERODE_PX = 1
#: A pixel shows a face when its chroma (its colour less its grey part) is at
#: least this long (of 255) and within this angle of the face colour's chroma.
MIN_CHROMA, MAX_HUE_DEG = 12.0, 10.0
_HALF = 0.5 * stage.CUBE_SIZE
_SIDE_MARGIN = 1e-3 * stage.CUBE_SIZE  # of a face's side edges, where its ends are bracketed
#: How far a rasterised edge may lie from the true one, in pixels: vertices are
#: snapped to 1/256 of a pixel (llvmpipe's 8 sub-pixel bits).
_SNAP_PX = math.sqrt(2) / 512


@dataclass(frozen=True, kw_only=True)
class PoseTolerance:
    """How closely a read pose must match a known one: the rotation in degrees, the
    centre in scene units."""

    rotation_deg: float
    centre: float


#: How closely a frame's pose is read back, by the backend that rendered it, and so how
#: closely the audit demands it match the pose the frame's transform describes.
#: OSMesa (llvmpipe) draws every pixel by its centre; EGL's MSAA blends the edges the
#: centre along a shared edge is read from, so it is allowed three times the rotation
#: and 2e-3 of the centre.  A backend
#: not named here (a test's fake) does not draw the stage's camera view: its frames'
#: poses are not read.
AGREEMENT = {
    "osmesa": PoseTolerance(rotation_deg=1e-3, centre=CENTRE_ATOL),
    "egl": PoseTolerance(rotation_deg=3e-3, centre=2e-3),
}


@dataclass(frozen=True, kw_only=True, eq=False)
class Camera:
    """A perspective camera: ``pose`` camera-to-world ``(4, 4)`` (OpenGL's: it looks
    down −z with +y up), ``yfov`` the vertical field of view in radians, and its
    near and far planes (the depth a frame may hold)."""

    pose: FloatArray
    yfov: float
    znear: float
    zfar: float
    #: Where in its pixel a depth was sampled, from the pixel's centre, in pixels (x to
    #: the right, y down the rows): (0, 0) where each pixel is drawn by its centre.
    depth_sample: tuple[float, float] = (0.0, 0.0)
    #: How far, in pixels, a face's edge may lie from the centre of a pixel that shows it:
    #: vertex snapping's only, where pixels are drawn by their centres; under MSAA a pixel
    #: the face only partly covers may show it.
    edge_slack_px: float = _SNAP_PX


#: The stage's camera, from :mod:`harness.render.stage`'s own constants.
STAGE_CAMERA = Camera(
    pose=stage.look_at(stage.CAMERA_EYE, stage.CAMERA_TARGET),
    yfov=math.radians(stage.CAMERA_FOV_DEG),
    znear=stage.Z_NEAR,
    zfar=stage.Z_FAR,
)
#: Under 4× MSAA the depth read back is the first sample's, which the standard pattern
#: puts at (0.375, 0.125) of the pixel from its lower-left corner; OSMesa samples centres.
#: A face may show in a pixel it covers only partly, up to a pixel from its edge.
MSAA_CAMERA = replace(STAGE_CAMERA, depth_sample=(-0.125, 0.375), edge_slack_px=1.0)
MSAA_BACKENDS = frozenset({"egl"})


def stage_camera(backend: str) -> Camera:
    """The stage's camera as ``backend`` samples its depth and covers its edges."""
    return MSAA_CAMERA if backend in MSAA_BACKENDS else STAGE_CAMERA


@dataclass(frozen=True, kw_only=True, eq=False)
class FaceFit:
    """The plane fitted to one seen face: its world points X satisfy ``normal · X = offset``."""

    name: str  #: ``"+x"`` … ``"-z"``, the face's model normal
    normal: FloatArray  #: ``(3,)`` unit outward normal, world
    offset: float
    pixels: int  #: interior pixels fitted
    rms: float  #: their root-mean-square distance from the plane, scene units


@dataclass(frozen=True, kw_only=True, eq=False)
class ReadPose:
    """The cube's pose as one frame shows it.

    ``rotation`` is ``None`` with fewer than two faces seen; with one,
    ``unknown_turn_axis`` is its world normal, the turn about which the frame
    does not show.  ``centre`` is ``None`` unless every component is known
    within :data:`CENTRE_ATOL`; ``unknown_centre_axes`` ``(k, 3)`` holds the
    world directions it is not known along (two in a face's plane with one
    face seen, the shared edge with two).  With two faces, ``edge_segment`` is
    the segment along their shared edge that their pixels confine the centre
    to (``None`` where an end of the faces is cut off by the image border or
    hidden); ``centre`` is its midpoint when it is short enough.
    """

    faces: tuple[FaceFit, ...]
    rotation: Quaternion | None
    centre: FloatArray | None
    unknown_turn_axis: FloatArray | None = None
    unknown_centre_axes: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    edge_segment: tuple[FloatArray, FloatArray] | None = None

    @property
    def face_names(self) -> tuple[str, ...]:
        return tuple(face.name for face in self.faces)


@dataclass(frozen=True, kw_only=True, eq=False)
class CubePose:
    """A pose known exactly: ``rotation`` model-to-world and ``centre`` ``(3,)``, world."""

    rotation: Quaternion
    centre: FloatArray


class _Posed(Protocol):
    @property
    def rotation(self) -> Quaternion | None: ...
    @property
    def centre(self) -> FloatArray | None: ...


@dataclass(frozen=True, kw_only=True, eq=False)
class PoseDifference:
    """What separates two poses; a field is ``None`` where either pose leaves it unknown.

    ``turn`` is q_actual · q_golden⁻¹ (w ≥ 0, the shorter way round), ``angle_deg``
    its angle in [0, 180] and ``axis`` its unit world axis, ``None`` also when the
    angle is below :data:`AXIS_MIN_DEG`.  ``centre_offset`` is actual − golden,
    each centre taken as the midpoint of its ``edge_segment`` where it has one;
    ``offset_bound`` bounds the error that adds (0 where neither has one).
    """

    turn: Quaternion | None
    angle_deg: float | None
    axis: FloatArray | None
    centre_offset: FloatArray | None
    offset_bound: float = 0.0


@dataclass(frozen=True, kw_only=True)
class Agreement:
    """How far a frame's read pose is from a pose known exactly, in what the frame shows.

    ``angle_deg`` is the angle of the turn between the read rotation and the
    known one; with one face seen, the angle between its fitted normal and
    the one the known pose gives it (the turn about it is not shown).
    ``centre_error`` is the known centre's distance from what the frame
    confines the centre to: the read centre (three faces), the edge segment
    (two faces), or else the seen faces' planes (one face, or two with an end
    hidden: its distance along their normals only).  ``None`` where no face
    is seen.  ``rotation_read`` and ``centre_read`` say which of these it is.
    """

    faces: tuple[str, ...]
    angle_deg: float | None
    centre_error: float | None
    rotation_read: str = ""  #: ``"rotation"``, ``"normal"`` or ``""`` (nothing seen)
    centre_read: str = ""  #: ``"centre"``, ``"edge segment"``, ``"planes"`` or ``""``

    def within(self, tolerance: PoseTolerance) -> bool:
        """Whether every figure the frame determines is within ``tolerance``."""
        return (self.angle_deg is None or self.angle_deg <= tolerance.rotation_deg) and (
            self.centre_error is None or self.centre_error <= tolerance.centre
        )


def cube_pose(transform: FloatArray) -> CubePose:
    """The pose a cube transform puts the cube in.

    Parameters
    ----------
    transform : array, shape (4, 4)
        The cube's model-to-world transform, as handed to the renderer.

    Returns
    -------
    CubePose
        Its rotation, and where it takes the cube's centre (the model origin).
    """
    matrix = np.asarray(transform, dtype=float)
    return CubePose(rotation=Quaternion.from_matrix(matrix), centre=matrix[:3, 3].copy())


def pose_difference(actual: _Posed, golden: _Posed) -> PoseDifference:
    """The turn and the shift that take ``golden``'s pose to ``actual``'s.

    Parameters
    ----------
    actual, golden : ReadPose or CubePose
        The two poses; q and −q are one orientation.

    Returns
    -------
    PoseDifference
        The turn q_actual · q_golden⁻¹ and the centre's offset (with the bound on
        it that two-face views add); what either pose leaves unknown is ``None``.
    """
    turn = angle = axis = None
    if actual.rotation is not None and golden.rotation is not None:
        turn = (actual.rotation * golden.rotation.inverse()).normalized()
        if turn.w < 0:
            turn = -turn
        unit_axis, radians = turn.to_axis_angle()
        angle = math.degrees(float(radians))
        axis = unit_axis if angle >= AXIS_MIN_DEG else None
    mine, theirs = _centre_estimate(actual), _centre_estimate(golden)
    if mine is None or theirs is None:
        return PoseDifference(turn=turn, angle_deg=angle, axis=axis, centre_offset=None)
    return PoseDifference(
        turn=turn,
        angle_deg=angle,
        axis=axis,
        centre_offset=mine[0] - theirs[0],
        offset_bound=mine[1] + theirs[1],
    )


def agreement(read: ReadPose, known: CubePose) -> Agreement:
    """How far ``read`` is from ``known``, in what the frame determines.

    Parameters
    ----------
    read : ReadPose
        A frame's pose, as :func:`read_pose` read it back.
    known : CubePose
        The pose it should show (the frame's transform's, :func:`cube_pose`).

    Returns
    -------
    Agreement
        The rotation's error in degrees and the centre's in scene units, each
        of what the frame shows (see :class:`Agreement`); ``None`` with no face.
    """
    if not read.faces:
        return Agreement(faces=(), angle_deg=None, centre_error=None)
    if read.rotation is not None:
        angle = pose_difference(read, known).angle_deg
        rotation_read = "rotation"
    else:
        (face,) = read.faces
        expected = known.rotation.rotate(_MODEL_NORMALS[_NAMES.index(face.name)])
        angle = _degrees_between(face.normal, np.asarray(expected))
        rotation_read = "normal"
    centre = np.asarray(known.centre, dtype=float)
    if read.edge_segment is not None:
        error, centre_read = _segment_distance(centre, read.edge_segment), "edge segment"
    elif read.centre is not None:
        error, centre_read = float(np.linalg.norm(read.centre - centre)), "centre"
    else:  # each seen face's plane lies half a cube from the centre, along its normal
        off = [float(face.normal @ centre) + _HALF - face.offset for face in read.faces]
        error, centre_read = math.hypot(*off), "planes"
    return Agreement(
        faces=read.face_names,
        angle_deg=angle,
        centre_error=error,
        rotation_read=rotation_read,
        centre_read=centre_read,
    )


def _degrees_between(a: FloatArray, b: FloatArray) -> float:
    return math.degrees(math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b)))


def _segment_distance(point: FloatArray, segment: tuple[FloatArray, FloatArray]) -> float:
    """The distance from ``point`` to the segment ``(start, end)``."""
    start, end = segment
    span = end - start
    length = float(span @ span)
    along = 0.0 if length == 0 else float(np.clip((point - start) @ span / length, 0.0, 1.0))
    return float(np.linalg.norm(point - (start + along * span)))


def _centre_estimate(pose: _Posed) -> tuple[FloatArray, float] | None:
    """A pose's centre and a bound on its error: the midpoint of a read pose's edge
    segment where it has one, else its centre (bound 0); ``None`` where unknown."""
    if isinstance(pose, ReadPose) and pose.edge_segment is not None:
        start, end = pose.edge_segment
        return (start + end) / 2, float(np.linalg.norm(end - start)) / 2
    return None if pose.centre is None else (np.asarray(pose.centre, dtype=float), 0.0)


def read_pose(
    color: NDArray[np.uint8], depth: NDArray[np.float32], *, camera: Camera = STAGE_CAMERA
) -> ReadPose:
    """The cube's pose in one rendered frame of the stage.

    Parameters
    ----------
    color : array of uint8, shape (H, W, 3)
        RGB, top row first.
    depth : array of float32, shape (H, W)
        Distance along the view axis (linear eye-space depth, as pyrender gives
        it), 0 where nothing was drawn.
    camera : Camera
        The camera that took the frame: the stage's unless given.

    Returns
    -------
    ReadPose
        The faces seen and their planes, the rotation and the centre where
        the frame determines them, and what it leaves unknown.
    """
    height, width = depth.shape
    if color.shape != (height, width, 3) or color.dtype != np.uint8:
        raise ValueError(
            f"color: expected ({height}, {width}, 3) uint8, got {color.shape} {color.dtype}"
        )
    drawn = depth > 0
    if np.any(drawn & ((depth < camera.znear) | (depth > camera.zfar))):
        raise ValueError(f"depth: expected 0 or distances in [{camera.znear}, {camera.zfar}]")
    window = _window(drawn, margin=ERODE_PX + 2)
    if window is None:
        return ReadPose(faces=(), rotation=None, centre=None, unknown_centre_axes=np.eye(3))
    drawn, depth = drawn[window], depth[window]
    labels, strength = _labels(color[window], drawn)
    interior = _interior(labels, ERODE_PX)
    rays = _rays(camera, (width, height), window)
    to_world, eye = camera.pose[:3, :3], camera.pose[:3, 3]
    fits: list[FaceFit] = []
    seen: list[int] = []
    centroids = []
    for k, name in enumerate(_NAMES):
        mask = interior & (labels == k)
        if np.count_nonzero(mask) < MIN_FACE_PIXELS:
            continue
        normal, offset, points = _fit_plane(rays[mask], depth[mask])
        rms = float(np.sqrt(np.mean((points @ normal - offset) ** 2)))
        world = to_world @ normal
        offset += float(world @ eye)
        fits.append(FaceFit(name=name, normal=world, offset=offset, pixels=len(points), rms=rms))
        seen.append(k)
        centroids.append(to_world @ points.mean(axis=0) + eye)
    fitted = np.array([fit.normal for fit in fits]).reshape(-1, 3)
    if len(fits) < 2:
        return ReadPose(
            faces=tuple(fits),
            rotation=None,
            centre=None,
            unknown_turn_axis=fitted[0] if fits else None,
            unknown_centre_axes=_complement(fitted),
        )
    weights = np.array([fit.pixels for fit in fits], dtype=float)
    matrix = _kabsch(_MODEL_NORMALS[seen], fitted, weights)
    rotation = Quaternion.from_matrix(matrix)
    normals = _MODEL_NORMALS[seen] @ matrix.T  # the fitted normals, made consistent
    offsets = np.einsum("ij,ij->i", normals, np.array(centroids))
    centre, *_ = np.linalg.lstsq(normals, offsets - _HALF, rcond=None)
    if len(fits) == 3:
        return ReadPose(faces=tuple(fits), rotation=rotation, centre=centre)
    edge = np.cross(normals[0], normals[1])
    edge /= np.linalg.norm(edge)
    inside = [
        (labels == k) & (strength >= 0.5 * np.median(strength[interior & (labels == k)]))
        for k in seen
    ]
    outside = ~drawn | ((labels >= 0) & ~np.isin(labels, seen))
    bracket = _bracket(
        rays @ to_world.T, eye, normals, centre, edge, inside, outside, camera.edge_slack_px
    )
    if bracket is None:
        return ReadPose(
            faces=tuple(fits), rotation=rotation, centre=None, unknown_centre_axes=edge[None, :]
        )
    low, high = bracket
    segment = (centre + low * edge, centre + high * edge)
    if (high - low) / 2 > CENTRE_ATOL:
        return ReadPose(
            faces=tuple(fits),
            rotation=rotation,
            centre=None,
            unknown_centre_axes=edge[None, :],
            edge_segment=segment,
        )
    return ReadPose(
        faces=tuple(fits),
        rotation=rotation,
        centre=centre + (low + high) / 2 * edge,
        edge_segment=segment,
    )


# ----------------------------------------------------------------- internals
_MODEL_NORMALS = np.array(list(stage.FACE_COLORS), dtype=float)
_NAMES = tuple(
    "".join(("+" if c > 0 else "-") + axis for c, axis in zip(n, "xyz", strict=True) if c)
    for n in stage.FACE_COLORS
)


def _chroma(rgb: FloatArray) -> FloatArray:
    """A colour less its grey part (its mean over the channels), which is what white adds."""
    return np.asarray(rgb - rgb.mean(axis=-1, keepdims=True))


# pyrender lights a face by a grey factor times its colour, then writes c^(1/2.2):
# the written colour's chroma points the way the face colour's does, however lit.
_FACE_CHROMA = _chroma((np.array(list(stage.FACE_COLORS.values())) / 255.0) ** (1 / 2.2))
_FACE_CHROMA /= np.linalg.norm(_FACE_CHROMA, axis=1, keepdims=True)
_MIN_COSINE = math.cos(math.radians(MAX_HUE_DEG))

Window = tuple[slice, slice]


def _window(drawn: NDArray[np.bool_], margin: int) -> Window | None:
    """The rows and columns that hold every drawn pixel, ``margin`` more on each side."""
    rows, columns = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    if rows.size == 0:
        return None
    return (
        slice(max(int(rows[0]) - margin, 0), int(rows[-1]) + margin + 1),
        slice(max(int(columns[0]) - margin, 0), int(columns[-1]) + margin + 1),
    )


def _labels(
    color: NDArray[np.uint8], drawn: NDArray[np.bool_]
) -> tuple[NDArray[np.int8], FloatArray]:
    """Which face each pixel shows (its index in the stage's faces, −1 for none), and
    the length of its chroma along that face's (0 for none)."""
    chroma = _chroma(color[drawn].astype(float))
    cosines = chroma @ _FACE_CHROMA.T  # times the chroma's length
    best = np.argmax(cosines, axis=1)
    along = cosines[np.arange(len(best)), best]
    length = np.sqrt(np.einsum("ij,ij->i", chroma, chroma))
    shown = (length >= MIN_CHROMA) & (along >= _MIN_COSINE * length)
    labels = np.full(drawn.shape, -1, dtype=np.int8)
    strength = np.zeros(drawn.shape)
    labels[drawn] = np.where(shown, best, -1)
    strength[drawn] = np.where(shown, along, 0.0)
    return labels, strength


def _interior(labels: NDArray[np.int8], steps: int) -> NDArray[np.bool_]:
    """Pixels whose ``steps``-pixel neighbourhood holds their own label only."""
    height, width = labels.shape
    same = labels >= 0
    for _ in range(steps):
        inner = np.zeros_like(same)
        core = same[1:-1, 1:-1].copy()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                shifted = np.s_[1 + dy : height - 1 + dy, 1 + dx : width - 1 + dx]
                core &= same[shifted] & (labels[shifted] == labels[1:-1, 1:-1])
        inner[1:-1, 1:-1] = core
        same = inner
    return same


def _rays(camera: Camera, size: tuple[int, int], window: Window) -> FloatArray:
    """Camera-space rays through the centres of ``window``'s pixels ``(h, w, 3)``, scaled
    to z = −1, so that a pixel's point is its depth times its ray."""
    width, height = size
    tan = math.tan(camera.yfov / 2)
    dx, dy = camera.depth_sample
    x = (2 * (np.arange(width)[window[1]] + 0.5 + dx) / width - 1) * tan * width / height
    y = (1 - 2 * (np.arange(height)[window[0]] + 0.5 + dy) / height) * tan
    rays = np.empty((len(y), len(x), 3))
    rays[..., 0], rays[..., 1], rays[..., 2] = x[None, :], y[:, None], -1.0
    return rays


def _fit_plane(
    rays: FloatArray, depth: NDArray[np.float32]
) -> tuple[FloatArray, float, FloatArray]:
    """The plane n · P = offset (camera space, n the unit normal towards the camera)
    through the points depth · ray, and those points ``(N, 3)``.

    On a plane, 1/depth is linear in the ray's x and y: (α, β, −γ) · ray = 1/depth
    with (α, β, −γ) = normal / offset.  Fitting 1/depth is linear least squares,
    in the quantity the depth buffer quantises evenly.
    """
    design = np.column_stack([rays[:, 0], rays[:, 1], np.ones(len(rays))])
    (alpha, beta, gamma), *_ = np.linalg.lstsq(design, 1.0 / depth.astype(float), rcond=None)
    m = np.array([alpha, beta, -gamma])
    length = float(np.linalg.norm(m))
    return -m / length, -1.0 / length, rays * depth.astype(float)[:, None]


def _kabsch(model: FloatArray, seen: FloatArray, weights: FloatArray) -> FloatArray:
    """The rotation R ``(3, 3)`` minimising Σ w·|R·model − seen|² over rows of vectors."""
    u, _, vt = np.linalg.svd((model * weights[:, None]).T @ seen)
    flip = np.sign(np.linalg.det(vt.T @ u.T))
    return np.asarray(vt.T @ np.diag([1.0, 1.0, flip]) @ u.T)


def _complement(normals: FloatArray) -> FloatArray:
    """An orthonormal basis ``(3 − k, 3)`` of the directions perpendicular to ``k`` normals."""
    if len(normals) == 0:
        return np.eye(3)
    return np.asarray(np.linalg.svd(normals)[2][len(normals) :])


def _bracket(
    world_rays: FloatArray,
    eye: FloatArray,
    normals: FloatArray,
    centre: FloatArray,
    edge: FloatArray,
    inside: list[NDArray[np.bool_]],
    outside: NDArray[np.bool_],
    slack_px: float,
) -> tuple[float, float] | None:
    """The positions along ``edge``, from ``centre``, that two seen faces' pixels allow
    the centre: ``(low, high)``, or ``None`` where an end of the faces is not bracketed.

    Both faces span [s − h, s + h] along the edge, s the centre's position, and a
    pixel shows a face when its centre falls on it.  So every pixel ``inside``
    face i bounds s from one side, and every pixel ``outside`` both (background,
    or a third face) whose ray meets face i's plane within the face's width
    bounds it from the other.
    """
    inner: list[FloatArray] = []  # each pixel's t less and plus its slack, as rows
    outer: list[FloatArray] = []
    for i, (normal, across) in enumerate(((normals[0], normals[1]), (normals[1], normals[0]))):
        with np.errstate(divide="ignore", invalid="ignore"):
            reach = (float(normal @ (centre - eye)) + _HALF) / (world_rays @ normal)
            relative = eye - centre + reach[..., None] * world_rays
            t = relative @ edge
            slack = np.hypot(*np.gradient(t)) * slack_px
        pixels = np.stack([t - slack, t, t + slack], axis=-1)
        inner.append(pixels[inside[i]])
        beside = outside & (reach > 0) & (np.abs(relative @ across) < _HALF - _SIDE_MARGIN)
        outer.append(pixels[beside])
    t_in, t_out = np.concatenate(inner), np.concatenate(outer)
    if t_in.size == 0:
        return None
    above = t_out[t_out[:, 1] > t_in[:, 1].max()]
    below = t_out[t_out[:, 1] < t_in[:, 1].min()]
    if above.size == 0 or below.size == 0:
        return None
    low = max(float(t_in[:, 0].max()), float(below[:, 0].max()) + 2 * _HALF) - _HALF
    high = min(float(above[:, 2].min()), float(t_in[:, 2].min()) + 2 * _HALF) - _HALF
    if low > high:  # pixels that contradict each other (blended ones, under MSAA): the
        return None  # centre along the edge is not told
    return low, high

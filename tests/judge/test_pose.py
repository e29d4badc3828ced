"""harness.judge.pose on real OSMesa renders, against poses computed with scipy.

The expected poses never go through the project's quaternion module: the
rotations come from scipy's ``Rotation``, and a cube transform x ↦ R(x − r) + r
puts the cube's centre (the model origin) at r − R·r.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from harness.geometry.quaternion import Quaternion
from harness.geometry.rotations import AxisAngle
from harness.geometry.types import FloatArray, Vector
from harness.judge.pose import (
    AGREEMENT,
    AXIS_MIN_DEG,
    CENTRE_ATOL,
    STAGE_CAMERA,
    CubePose,
    PoseTolerance,
    ReadPose,
    agreement,
    cube_pose,
    pose_difference,
    read_pose,
)
from harness.render.renderer import PyrenderRenderer, shared_renderer
from harness.render.stage import CAMERA_EYE, CAMERA_TARGET, CUBE_SIZE, Stage
from harness.scene.frames import Frame, Pose
from harness.scene.loader import load_scene
from harness.scene.scene import Scene

ROOT = Path(__file__).resolve().parents[2]
SIZE = (256, 256)
ROTATION_DEG = 1e-3  # the agreement: the rotation within 0.001°
ORIGIN: Vector = (0.0, 0.0, 0.0)
TOWARDS_CAMERA = np.subtract(CAMERA_EYE, CAMERA_TARGET) / np.linalg.norm(
    np.subtract(CAMERA_EYE, CAMERA_TARGET)
)


@pytest.fixture(scope="module")
def gl() -> PyrenderRenderer:
    return shared_renderer("osmesa")


@pytest.fixture(scope="module")
def spin() -> Scene:
    return load_scene(ROOT / "scenes" / "spin.py")


@pytest.fixture(scope="module")
def spin_reads(gl: PyrenderRenderer, spin: Scene) -> dict[str, ReadPose]:
    """Every spin frame rendered from its primary representation, and read back."""
    reads = {}
    for frame in spin.frames:
        image = gl.render(frame.transforms()[frame.representations[0]], frame.pivot, spin.size)
        reads[frame.name] = read_pose(image.color, image.depth)
    return reads


def expected(frame: Frame) -> tuple[Rotation, FloatArray]:
    """The rotation and the centre a spin frame's inputs (an axis, degrees, a pivot)
    describe, by scipy."""
    assert isinstance(frame, Pose)
    assert isinstance(frame.rotation, AxisAngle)
    axis = np.asarray(frame.rotation.axis, dtype=float)
    rotation = Rotation.from_rotvec(
        axis / np.linalg.norm(axis) * math.radians(frame.rotation.angle)
    )
    pivot = np.asarray(frame.pivot, dtype=float)
    return rotation, pivot - rotation.apply(pivot)


def turn_deg(read: Quaternion, rotation: Rotation) -> float:
    """The angle between a read rotation and an expected one, by scipy."""
    return math.degrees((scipy_rotation(read).inv() * rotation).magnitude())


def scipy_rotation(q: Quaternion) -> Rotation:
    w, x, y, z = (float(c) for c in q.wxyz)
    return Rotation.from_quat([x, y, z, w])


def degrees_between(a: FloatArray, b: FloatArray) -> float:
    return math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b))))


def segment_distance(point: FloatArray, segment: tuple[FloatArray, FloatArray]) -> float:
    start, end = segment
    along = float(np.clip((point - start) @ (end - start) / np.sum((end - start) ** 2), 0, 1))
    return float(np.linalg.norm(point - (start + along * (end - start))))


def beyond_ends(point: FloatArray, segment: tuple[FloatArray, FloatArray]) -> float:
    """How far beyond the nearer end of ``segment`` the point lies, along it (0 if between)."""
    start, end = segment
    length = float(np.linalg.norm(end - start))
    along = float((point - start) @ (end - start)) / length
    return max(-along, along - length, 0.0)


def placed(columns: FloatArray, centre: FloatArray) -> FloatArray:
    """The cube transform with model axes ``columns`` (a rotation) and ``centre``."""
    transform = np.eye(4)
    transform[:3, :3], transform[:3, 3] = columns, centre
    return transform


def facing_camera(normals: tuple[FloatArray, FloatArray], twist_deg: float) -> FloatArray:
    """A rotation that points the mean of two model face normals (or one, given twice)
    straight at the camera, turned ``twist_deg`` about that line."""
    aim = (normals[0] + normals[1]) / np.linalg.norm(normals[0] + normals[1])
    onto = Rotation.align_vectors([TOWARDS_CAMERA], [aim])[0]
    return np.asarray(
        (Rotation.from_rotvec(TOWARDS_CAMERA * math.radians(twist_deg)) * onto).as_matrix()
    )


def render_read(gl: PyrenderRenderer, transform: FloatArray, pivot: Vector = ORIGIN) -> ReadPose:
    image = gl.render(transform, pivot, SIZE)
    return read_pose(image.color, image.depth)


# ------------------------------------------------------------------- tests
def test_the_stage_camera_is_the_one_pyrender_renders_with(gl: PyrenderRenderer) -> None:
    stage = Stage()  # after gl: pyrender imported once the OpenGL platform is chosen
    node = stage.scene.main_camera_node
    np.testing.assert_allclose(stage.scene.get_pose(node), STAGE_CAMERA.pose, atol=1e-12)
    assert math.isclose(node.camera.yfov, STAGE_CAMERA.yfov)
    assert (node.camera.znear, node.camera.zfar) == (STAGE_CAMERA.znear, STAGE_CAMERA.zfar)
    extents = np.ptp(stage.cube.mesh.primitives[0].positions, axis=0)
    np.testing.assert_allclose(extents, [CUBE_SIZE] * 3)


def test_every_spin_frame_reads_back_as_the_pose_its_inputs_describe(
    spin: Scene, spin_reads: dict[str, ReadPose]
) -> None:
    worst_rotation = worst_centre = 0.0
    for frame in spin.frames:
        read = spin_reads[frame.name]
        rotation, centre = expected(frame)
        assert read.rotation is not None, f"{frame.name}: {read.face_names}"  # oblique camera
        worst_rotation = max(worst_rotation, turn_deg(read.rotation, rotation))
        if read.centre is not None:
            worst_centre = max(worst_centre, float(np.linalg.norm(read.centre - centre)))
        else:  # two faces: the centre lies on the segment their extent allows
            assert len(read.faces) == 2, frame.name
            assert read.edge_segment is not None, frame.name
            assert segment_distance(centre, read.edge_segment) < 1e-5, frame.name
    assert worst_rotation < ROTATION_DEG
    assert worst_centre < CENTRE_ATOL
    assert sum(r.centre is not None for r in spin_reads.values()) >= 30  # most are determined


def test_three_faces_fix_the_centre_in_every_direction(
    spin: Scene, spin_reads: dict[str, ReadPose]
) -> None:
    three = [frame for frame in spin.frames if len(spin_reads[frame.name].faces) == 3]
    assert len(three) >= 24
    for frame in three:
        read = spin_reads[frame.name]
        assert read.centre is not None
        assert np.linalg.norm(read.centre - expected(frame)[1]) < 1e-5, frame.name
        assert read.unknown_centre_axes.shape == (0, 3)
        assert read.edge_segment is None
        assert all(face.rms < 1e-4 for face in read.faces)  # flat faces, fitted as planes


def test_two_frames_fifteen_degrees_apart_differ_by_fifteen_about_the_axis(
    spin: Scene, spin_reads: dict[str, ReadPose]
) -> None:
    frames = {frame.name: frame for frame in spin.frames}
    difference = pose_difference(spin_reads["inside_030"], spin_reads["inside_015"])
    assert difference.angle_deg is not None
    assert difference.axis is not None
    assert abs(difference.angle_deg - 15.0) < ROTATION_DEG
    frame = frames["inside_030"]
    assert isinstance(frame, Pose)
    rotation = frame.rotation
    assert isinstance(rotation, AxisAngle)
    assert degrees_between(difference.axis, np.asarray(rotation.axis)) < 0.01
    (_, centre_030), (_, centre_015) = (
        expected(frames["inside_030"]),
        expected(frames["inside_015"]),
    )
    assert difference.centre_offset is not None
    np.testing.assert_allclose(difference.centre_offset, centre_030 - centre_015, atol=2e-6)


@pytest.mark.parametrize("axis", [(0.3, -0.8, 0.52), (1.0, 0.0, 0.0), (-0.2, 0.4, -0.9)])
def test_a_tenth_of_a_degree_at_the_renderer_is_read_back(
    gl: PyrenderRenderer, spin: Scene, axis: tuple[float, float, float]
) -> None:
    unit = np.asarray(axis) / np.linalg.norm(axis)
    nudge = Rotation.from_rotvec(unit * math.radians(0.1)).as_matrix()
    for frame in spin.frames[::4]:
        transform = frame.transforms()[frame.representations[0]]
        turned = placed(nudge @ transform[:3, :3], transform[:3, 3])  # about the cube's centre
        difference = pose_difference(
            render_read(gl, turned, frame.pivot), render_read(gl, transform, frame.pivot)
        )
        assert difference.angle_deg is not None, frame.name
        assert difference.axis is not None, frame.name
        assert abs(difference.angle_deg - 0.1) < ROTATION_DEG, frame.name
        assert degrees_between(difference.axis, unit) < 0.2, frame.name


@pytest.mark.parametrize("twist", [0.0, 33.0])
def test_one_face_in_view_leaves_the_turn_about_its_normal_unknown(
    gl: PyrenderRenderer, twist: float
) -> None:
    plus_z = np.array([0.0, 0.0, 1.0])
    columns = facing_camera((plus_z, plus_z), twist)
    centre = np.array([0.1, -0.05, 0.2])
    read = render_read(gl, placed(columns, centre), tuple(centre))  # marker hidden inside
    assert read.face_names == ("+z",)
    assert read.rotation is None
    assert read.centre is None
    assert read.unknown_turn_axis is not None
    assert degrees_between(read.unknown_turn_axis, TOWARDS_CAMERA) < ROTATION_DEG
    assert read.unknown_centre_axes.shape == (2, 3)
    np.testing.assert_allclose(read.unknown_centre_axes @ TOWARDS_CAMERA, 0.0, atol=1e-6)
    (face,) = read.faces  # what is known: the plane, half a cube from the centre
    assert abs(face.normal @ centre + CUBE_SIZE / 2 - face.offset) < CENTRE_ATOL
    difference = pose_difference(read, cube_pose(placed(columns, centre)))
    assert difference.turn is None
    assert difference.axis is None
    assert difference.centre_offset is None


@pytest.mark.parametrize("shift", [0.0, 0.07, -0.19, 0.31])
@pytest.mark.parametrize("twist", [0.0, 50.0])
def test_two_faces_in_view_fix_the_centre_by_their_extent_or_say_not(
    gl: PyrenderRenderer, shift: float, twist: float
) -> None:
    columns = facing_camera((np.array([1.0, 0, 0]), np.array([0, 0, 1.0])), twist)
    edge = columns[:, 1]  # +x and +z meet along the model's y axis
    centre = np.array([0.05, 0.1, -0.1]) + shift * edge
    read = render_read(gl, placed(columns, centre), tuple(centre))  # marker hidden inside
    assert read.face_names == ("+x", "+z")
    assert read.rotation is not None
    assert turn_deg(read.rotation, Rotation.from_matrix(columns)) < ROTATION_DEG
    assert read.edge_segment is not None
    assert segment_distance(centre, read.edge_segment) < 1e-5  # the truth is on it
    start, end = read.edge_segment
    assert abs(float((end - start) @ edge)) == pytest.approx(float(np.linalg.norm(end - start)))
    half_length = float(np.linalg.norm(end - start)) / 2
    assert half_length < 1e-3  # the extent pins the centre down, where planes alone cannot
    if read.centre is not None:
        assert half_length <= CENTRE_ATOL
        assert np.linalg.norm(read.centre - centre) <= CENTRE_ATOL
    else:
        (unknown,) = read.unknown_centre_axes
        assert abs(unknown @ edge) > 1 - 1e-9


def test_two_faces_with_an_end_hidden_leave_the_centre_along_the_edge_unknown(
    gl: PyrenderRenderer,
) -> None:
    right, up, backward = (
        STAGE_CAMERA.pose[:3, 0],
        STAGE_CAMERA.pose[:3, 1],
        STAGE_CAMERA.pose[:3, 2],
    )
    columns = np.column_stack([backward + right, np.sqrt(2) * up, backward - right]) / np.sqrt(2)
    image = gl.render(placed(columns, np.zeros(3)), ORIGIN, SIZE)  # +x, +z; the edge upright
    seen = read_pose(image.color, image.depth)
    assert seen.face_names == ("+x", "+z")
    assert seen.edge_segment is not None
    color, depth = image.color.copy(), image.depth.copy()
    color[: SIZE[1] // 2], depth[: SIZE[1] // 2] = 200, 3.0  # a grey occluder over the top end
    read = read_pose(color, depth)
    assert read.face_names == ("+x", "+z")
    assert read.rotation is not None
    assert turn_deg(read.rotation, Rotation.from_matrix(columns)) < ROTATION_DEG
    assert read.centre is None
    assert read.edge_segment is None
    (unknown,) = read.unknown_centre_axes
    assert abs(unknown @ up) > 1 - 1e-9
    assert pose_difference(read, cube_pose(placed(columns, np.zeros(3)))).centre_offset is None


def test_random_poses_read_back_within_what_their_frames_allow(gl: PyrenderRenderer) -> None:
    rng = np.random.default_rng(25)
    by_faces = {1: 0, 2: 0, 3: 0}
    for _ in range(80):
        rotation = Rotation.random(random_state=rng)
        centre = rng.uniform(-0.3, 0.3, 3)
        read = render_read(gl, placed(rotation.as_matrix(), centre), tuple(rng.uniform(-1, 1, 3)))
        by_faces[len(read.faces)] += 1
        if read.rotation is not None:
            assert turn_deg(read.rotation, rotation) < ROTATION_DEG
        if read.centre is not None:
            assert np.linalg.norm(read.centre - centre) < CENTRE_ATOL
        if read.edge_segment is not None:  # rasterised edges, snapped vertices allowed for
            assert beyond_ends(centre, read.edge_segment) < 1e-7
            assert segment_distance(centre, read.edge_segment) < 1e-5
    assert by_faces[2] >= 20
    assert by_faces[3] >= 40


def test_minus_q_and_q_give_the_same_difference(spin_reads: dict[str, ReadPose]) -> None:
    actual, golden = spin_reads["outside_105"], spin_reads["outside_060"]
    assert actual.rotation is not None
    assert golden.rotation is not None
    plain = pose_difference(actual, golden)
    for a, g in [
        (-actual.rotation, golden.rotation),
        (actual.rotation, -golden.rotation),
        (-actual.rotation, -golden.rotation),
    ]:
        flipped = pose_difference(
            dataclasses.replace(actual, rotation=a), dataclasses.replace(golden, rotation=g)
        )
        assert flipped.turn == plain.turn
        assert flipped.angle_deg == plain.angle_deg
        np.testing.assert_array_equal(flipped.axis, plain.axis)
    assert plain.angle_deg is not None
    assert abs(plain.angle_deg - 45.0) < ROTATION_DEG


def test_a_near_identity_turn_has_no_axis() -> None:
    centre = np.zeros(3)
    base = CubePose(rotation=Quaternion.from_axis_angle((1, 2, 3), 0.7), centre=centre)
    tiny = CubePose(
        rotation=Quaternion.from_axis_angle((0, 0, 1), AXIS_MIN_DEG / 2, degrees=True)
        * base.rotation,
        centre=centre,
    )
    difference = pose_difference(tiny, base)
    assert difference.angle_deg is not None
    assert abs(difference.angle_deg - AXIS_MIN_DEG / 2) < 1e-9
    assert difference.axis is None
    assert pose_difference(base, base).angle_deg == pytest.approx(0.0, abs=1e-12)


def test_an_empty_frame_determines_nothing() -> None:
    read = read_pose(np.zeros((32, 32, 3), np.uint8), np.zeros((32, 32), np.float32))
    assert read.faces == ()
    assert read.rotation is None
    assert read.centre is None
    assert read.unknown_turn_axis is None
    assert read.unknown_centre_axes.shape == (3, 3)


def test_mismatched_images_are_refused() -> None:
    with pytest.raises(ValueError, match=r"color: expected \(32, 32, 3\) uint8"):
        read_pose(np.zeros((32, 31, 3), np.uint8), np.zeros((32, 32), np.float32))
    with pytest.raises(ValueError, match="depth: expected 0 or distances"):
        read_pose(np.zeros((8, 8, 3), np.uint8), np.full((8, 8), 0.5, np.float32))


# ------------------------------------------------------------- agreement
def test_every_spin_frame_agrees_with_its_inputs_in_what_it_shows(
    spin: Scene, spin_reads: dict[str, ReadPose]
) -> None:
    tolerance = AGREEMENT["osmesa"]
    seen = set()
    for frame in spin.frames:
        rotation, centre = expected(frame)
        known = CubePose(rotation=Quaternion(*scipy_wxyz(rotation)), centre=centre)
        found = agreement(spin_reads[frame.name], known)
        assert found.within(tolerance), (frame.name, found)
        seen.add((len(found.faces), found.rotation_read, found.centre_read))
    assert seen == {(3, "rotation", "centre"), (2, "rotation", "edge segment")}


def test_a_wrong_pose_is_told_by_how_far_off_it_is(spin_reads: dict[str, ReadPose]) -> None:
    read = spin_reads["outside_105"]
    assert read.rotation is not None
    assert read.centre is not None
    turn = Quaternion.from_axis_angle((0.2, -1.0, 0.4), 0.01, degrees=True)
    off = CubePose(rotation=turn * read.rotation, centre=read.centre + np.array([0.0, 3e-4, 0.0]))
    found = agreement(read, off)
    assert found.angle_deg == pytest.approx(0.01, abs=1e-9)
    assert found.centre_error == pytest.approx(3e-4, abs=1e-12)
    assert not found.within(AGREEMENT["osmesa"])
    assert found.within(PoseTolerance(rotation_deg=0.02, centre=4e-4))


def test_one_face_agrees_by_its_normal_and_its_plane(gl: PyrenderRenderer) -> None:
    plus_z = np.array([0.0, 0.0, 1.0])
    columns = facing_camera((plus_z, plus_z), 33.0)
    centre = np.array([0.1, -0.05, 0.2])
    read = render_read(gl, placed(columns, centre), tuple(centre))
    truth = cube_pose(placed(columns, centre))
    found = agreement(read, truth)
    assert (found.rotation_read, found.centre_read) == ("normal", "planes")
    assert found.within(AGREEMENT["osmesa"])
    twisted = Rotation.from_rotvec(TOWARDS_CAMERA * math.radians(5.0)).as_matrix() @ columns
    assert agreement(read, cube_pose(placed(twisted, centre))).within(AGREEMENT["osmesa"])
    tilted = Rotation.from_rotvec([0.0, math.radians(0.01), 0.0]).as_matrix() @ columns
    tilt = agreement(read, cube_pose(placed(tilted, centre)))  # the normal shows a tilt
    assert tilt.angle_deg is not None
    assert tilt.angle_deg > 5e-3
    in_plane = columns[:, 0]  # the model's x axis: along the +z face
    along = agreement(read, cube_pose(placed(columns, centre + 2e-3 * in_plane)))
    assert along.centre_error is not None
    assert along.centre_error < CENTRE_ATOL  # a shift within the face's plane is not seen
    shifted = agreement(read, cube_pose(placed(columns, centre + 1e-3 * TOWARDS_CAMERA)))
    assert shifted.centre_error == pytest.approx(1e-3, abs=1e-4)


def test_two_faces_with_an_end_hidden_agree_by_their_planes(gl: PyrenderRenderer) -> None:
    right, up, backward = (STAGE_CAMERA.pose[:3, i] for i in range(3))
    columns = np.column_stack([backward + right, np.sqrt(2) * up, backward - right]) / np.sqrt(2)
    image = gl.render(placed(columns, np.zeros(3)), ORIGIN, SIZE)
    color, depth = image.color.copy(), image.depth.copy()
    color[: SIZE[1] // 2], depth[: SIZE[1] // 2] = 200, 3.0  # a grey occluder over the top end
    read = read_pose(color, depth)
    found = agreement(read, cube_pose(placed(columns, np.zeros(3))))
    assert (found.rotation_read, found.centre_read) == ("rotation", "planes")
    assert found.within(AGREEMENT["osmesa"])
    along_edge = agreement(read, cube_pose(placed(columns, 0.05 * up)))
    assert along_edge.centre_error is not None
    assert along_edge.centre_error < CENTRE_ATOL  # the hidden end leaves it free along the edge


def test_nothing_in_view_agrees_with_anything() -> None:
    read = read_pose(np.zeros((32, 32, 3), np.uint8), np.zeros((32, 32), np.float32))
    found = agreement(read, cube_pose(np.eye(4)))
    assert (found.angle_deg, found.centre_error, found.faces) == (None, None, ())
    assert found.within(PoseTolerance(rotation_deg=0.0, centre=0.0))


def scipy_wxyz(rotation: Rotation) -> tuple[float, float, float, float]:
    x, y, z, w = rotation.as_quat()
    return float(w), float(x), float(y), float(z)

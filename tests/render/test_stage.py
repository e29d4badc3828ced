"""render.stage: the camera looks where it should, and the cube's faces tell rotations apart."""

from __future__ import annotations

import numpy as np

from harness.geometry import matrices
from harness.render.stage import CAMERA_EYE, FACE_COLORS, Stage, look_at


def test_look_at_places_the_camera_at_eye_facing_the_target_with_y_up() -> None:
    eye, target = (3.0, 2.0, 5.0), (0.5, 0.0, -1.0)
    pose = look_at(eye, target)
    rotation = pose[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) > 0
    np.testing.assert_allclose(pose[:3, 3], eye)
    forward = -rotation[:, 2]  # OpenGL cameras look down their −z
    towards = np.subtract(target, eye) / np.linalg.norm(np.subtract(target, eye))
    np.testing.assert_allclose(forward, towards, atol=1e-12)
    assert rotation[1, 1] > 0  # the camera's up has a positive world y
    assert abs(rotation[1, 0]) < 1e-12  # and its right is level


def test_every_face_has_a_colour_far_from_every_other_face() -> None:
    """Any wrong rotation moves some face onto another's place: that must show far beyond
    the default colour threshold (8 levels)."""
    assert sorted(FACE_COLORS) == sorted(
        tuple(int(v) for v in s * np.eye(3)[i]) for i in range(3) for s in (1, -1)
    )
    colors = np.array(list(FACE_COLORS.values()), dtype=int)
    gaps = np.abs(colors[:, None, :] - colors[None, :, :]).max(axis=-1)
    assert gaps[~np.eye(6, dtype=bool)].min() > 100


def test_the_camera_sees_three_faces_obliquely() -> None:
    """From the oblique eye no face is edge-on: the view direction has no zero component."""
    view = np.asarray(CAMERA_EYE) / np.linalg.norm(CAMERA_EYE)
    assert np.min(np.abs(view)) > 0.3


def test_place_moves_the_cube_and_the_marker_only() -> None:
    stage = Stage()
    camera_before = [n.matrix.copy() for n in stage.scene.camera_nodes]
    transform = matrices.rotation_about(
        matrices.matrix_from_axis_angle((0, 1, 0), 30, degrees=True), (0.2, 0.0, 0.1)
    )
    stage.place(transform, (0.2, 0.0, 0.1))
    np.testing.assert_allclose(stage.scene.get_pose(stage.cube), transform)
    np.testing.assert_allclose(
        stage.scene.get_pose(stage.marker), matrices.translation((0.2, 0.0, 0.1))
    )
    camera_after = [n.matrix for n in stage.scene.camera_nodes]
    assert all(np.array_equal(a, b) for a, b in zip(camera_before, camera_after, strict=True))


def test_the_cube_faces_are_coloured_by_their_normals() -> None:
    stage = Stage()
    (primitive,) = stage.cube.mesh.primitives
    colors = np.asarray(primitive.color_0)[:, :3]
    normals = np.asarray(primitive.normals)
    for normal, color in FACE_COLORS.items():
        facing = np.all(np.isclose(normals, normal), axis=1)
        assert facing.any()
        expected = np.asarray(color) / 255 if colors.dtype.kind == "f" else np.asarray(color)
        np.testing.assert_allclose(colors[facing], np.broadcast_to(expected, colors[facing].shape))

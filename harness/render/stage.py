"""The fixed set every scene is rendered on.

* A unit cube centred on the origin, flat-shaded, +x red, −x cyan, +y green, −y magenta,
  +z blue, −z yellow, so that no symmetry of the cube can hide a wrong rotation.
* A small white sphere at the pivot; between frames, only it and the cube's pose change.
* A perspective camera aimed obliquely at the origin (no face edge-on or square-on for
  long), a directional light over its shoulder, ambient light and a black background.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.geometry import matrices
from harness.geometry.types import FloatArray, Vector

FACE_COLORS = {
    (1, 0, 0): (230, 40, 40),
    (-1, 0, 0): (40, 220, 220),
    (0, 1, 0): (40, 200, 60),
    (0, -1, 0): (220, 50, 220),
    (0, 0, 1): (50, 80, 240),
    (0, 0, -1): (240, 220, 40),
}
CUBE_SIZE = 1.0  # the edge length
CAMERA_EYE = (3.8, 2.9, 5.2)
CAMERA_TARGET = (0.0, 0.0, 0.0)
CAMERA_FOV_DEG = 40.0
Z_NEAR, Z_FAR = 2.0, 20.0
MARKER_RADIUS = 0.06


def look_at(eye: tuple[float, float, float], target: tuple[float, float, float]) -> FloatArray:
    """Camera-to-world pose at ``eye`` looking at ``target`` with +y up (OpenGL: −z forward)."""
    eye_v, target_v = np.asarray(eye, float), np.asarray(target, float)
    backward = eye_v - target_v
    backward /= np.linalg.norm(backward)
    right = np.cross([0.0, 1.0, 0.0], backward)
    right /= np.linalg.norm(right)
    up = np.cross(backward, right)
    pose = matrices.translation(eye_v)
    pose[:3, :3] = np.stack([right, up, backward], axis=-1)
    return pose


class Stage:
    """The pyrender scene, with handles on the two nodes that move."""

    def __init__(self) -> None:
        import pyrender
        import trimesh

        cube = trimesh.creation.box(extents=(CUBE_SIZE,) * 3)
        normals = np.rint(cube.face_normals).astype(int).tolist()
        colors = np.array([(*FACE_COLORS[(x, y, z)], 255) for x, y, z in normals])
        cube.visual.face_colors = colors.astype(np.uint8)
        marker = trimesh.creation.icosphere(subdivisions=2, radius=MARKER_RADIUS)
        marker.visual.face_colors = np.array([255, 255, 255, 255], dtype=np.uint8)

        self.scene: Any = pyrender.Scene(bg_color=[0.0, 0.0, 0.0, 1.0], ambient_light=[0.45] * 3)
        self.cube: Any = self.scene.add(pyrender.Mesh.from_trimesh(cube, smooth=False))
        self.marker: Any = self.scene.add(pyrender.Mesh.from_trimesh(marker, smooth=False))
        camera = pyrender.PerspectiveCamera(
            yfov=np.deg2rad(CAMERA_FOV_DEG), znear=Z_NEAR, zfar=Z_FAR
        )
        camera_pose = look_at(CAMERA_EYE, CAMERA_TARGET)
        self.scene.add(camera, pose=camera_pose)
        light_pose = look_at((2.0, 7.0, 5.0), (0.0, 0.0, 0.0))
        self.scene.add(
            pyrender.DirectionalLight(color=[1.0, 1.0, 1.0], intensity=2.5), pose=light_pose
        )

    def place(self, cube_transform: FloatArray, pivot: Vector) -> None:
        """Place the cube by a ``4×4`` transform and move the marker to ``pivot``."""
        self.scene.set_pose(self.cube, pose=cube_transform)
        self.scene.set_pose(self.marker, pose=matrices.translation(pivot))

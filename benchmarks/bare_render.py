"""The floor ``bench_check.py`` measures ``harness check`` against, as a process of its own.

    python benchmarks/bare_render.py POSES.npz [--digest]

It never imports ``harness``: it builds the same stage as ``harness.stage``
(the face-coloured cube, the pivot marker, camera and lights) with trimesh
and pyrender on OSMesa, applies the same shader-cache fix as
``harness.render``, and renders each pose in ``POSES.npz`` (arrays
``poses`` ``(N, 4, 4)``, ``pivots`` ``(N, 3)``, ``sizes`` ``(N, 2)`` as
width, height; one renderer per size), reading back colour and depth.  That
is everything a check must do at the least; what ``check`` takes beyond it is
the harness's cost.

``--digest`` prints one SHA-256 of every image's colour and depth bytes, in
order, so that the benchmark can confirm that this script renders the very
pixels ``check`` does; it is off while timing.
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import os
from typing import Any

os.environ["PYOPENGL_PLATFORM"] = "osmesa"  # before OpenGL is first imported

import numpy as np
import OpenGL.contextdata
import pyrender
import trimesh

# The stage of harness.stage, restated.
FACE_COLORS = {
    (1, 0, 0): (230, 40, 40),
    (-1, 0, 0): (40, 220, 220),
    (0, 1, 0): (40, 200, 60),
    (0, -1, 0): (220, 50, 220),
    (0, 0, 1): (50, 80, 240),
    (0, 0, -1): (240, 220, 40),
}
CAMERA_EYE = (3.8, 2.9, 5.2)
LIGHT_EYE = (2.0, 7.0, 5.0)


def look_at(eye: tuple[float, float, float]) -> Any:
    """Camera-to-world pose at ``eye`` looking at the origin with +y up."""
    backward = np.asarray(eye, float)
    backward /= np.linalg.norm(backward)
    right = np.cross([0.0, 1.0, 0.0], backward)
    right /= np.linalg.norm(right)
    pose = np.eye(4)
    pose[:3, :3] = np.stack([right, np.cross(backward, right), backward], axis=-1)
    pose[:3, 3] = eye
    return pose


def stage() -> tuple[Any, Any, Any]:
    """The pyrender scene and its cube and marker nodes."""
    cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    normals = np.rint(cube.face_normals).astype(int).tolist()
    colors = np.array([(*FACE_COLORS[(x, y, z)], 255) for x, y, z in normals])
    cube.visual.face_colors = colors.astype(np.uint8)
    marker = trimesh.creation.icosphere(subdivisions=2, radius=0.06)
    marker.visual.face_colors = np.array([255, 255, 255, 255], dtype=np.uint8)
    scene = pyrender.Scene(bg_color=[0.0, 0.0, 0.0, 1.0], ambient_light=[0.45] * 3)
    cube_node = scene.add(pyrender.Mesh.from_trimesh(cube, smooth=False))
    marker_node = scene.add(pyrender.Mesh.from_trimesh(marker, smooth=False))
    camera = pyrender.PerspectiveCamera(yfov=np.deg2rad(40.0), znear=2.0, zfar=20.0)
    scene.add(camera, pose=look_at(CAMERA_EYE))
    light = pyrender.DirectionalLight(color=[1.0, 1.0, 1.0], intensity=2.5)
    scene.add(light, pose=look_at(LIGHT_EYE))
    return scene, cube_node, marker_node


def key_contexts_by_address() -> None:
    """pyrender's shader cache keys on PyOpenGL's context handle, a new object on
    every call with OSMesa; key it on the address instead (see harness.render)."""
    original = OpenGL.contextdata.getContext

    def get_context(context: Any = None) -> Any:
        handle = original(context)
        return handle if isinstance(handle, int) else ctypes.cast(handle, ctypes.c_void_p).value

    OpenGL.contextdata.getContext = get_context


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("poses")
    parser.add_argument("--digest", action="store_true")
    args = parser.parse_args()
    work = np.load(args.poses)
    key_contexts_by_address()
    stages: dict[tuple[int, int], tuple[Any, Any, Any, Any]] = {}  # one per size, as harness
    digest = hashlib.sha256()
    for pose, pivot, (width, height) in zip(
        work["poses"], work["pivots"], work["sizes"], strict=True
    ):
        size = (int(width), int(height))
        if size not in stages:
            stages[size] = (pyrender.OffscreenRenderer(*size), *stage())
        renderer, scene, cube, marker = stages[size]
        scene.set_pose(cube, pose=pose)
        marker_pose = np.eye(4)
        marker_pose[:3, 3] = pivot
        scene.set_pose(marker, pose=marker_pose)
        color, depth = renderer.render(scene)
        if args.digest:
            digest.update(np.ascontiguousarray(color[..., :3]).data)
            digest.update(np.ascontiguousarray(depth).data)
    if args.digest:
        print(digest.hexdigest())


if __name__ == "__main__":
    main()

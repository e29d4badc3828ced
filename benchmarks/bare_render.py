"""The floor ``bench_check.py`` measures ``harness check`` against, as a process of its own.

    python benchmarks/bare_render.py POSES.npz [--digest] [--direct-readback] [--lean-imports]

It never imports ``harness``: it builds the same stage as ``harness.render.stage``
(the face-coloured cube, the pivot marker, camera and lights) with trimesh
and pyrender on OSMesa, applies the same shader-cache fix as
``harness.render.renderer``, and renders each pose in ``POSES.npz`` (arrays
``poses`` ``(N, 4, 4)``, ``pivots`` ``(N, 3)``, ``sizes`` ``(N, 2)`` as
width, height; one renderer per size), reading back colour and depth.  That
is everything a check must do at the least; what ``check`` takes beyond it is
the harness's cost.

``--digest`` prints one SHA-256 of every image's colour and depth bytes, in
order, so that the benchmark can confirm that this script renders the very
pixels ``check`` does; it is off while timing.

``--direct-readback`` reads colour and depth back as ``harness.render.readback``
does (restated here: the same bytes as pyrender's readback, with fewer
passes over them), so that the harness's faster readback is not counted as
less overhead: the benchmark's like-for-like baseline.

``--lean-imports`` loads no more than the harness's render process does
(``harness.render.render_process``, restated: neither pyrender's viewer, pyglet,
nor trimesh's soft dependency scipy), so that the benchmark can show what
the harness's start saves that way apart from its overhead.
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import os
import sys
import types
from typing import Any

os.environ["PYOPENGL_PLATFORM"] = "osmesa"  # before OpenGL is first imported


if "--lean-imports" in sys.argv:  # read before the imports it changes
    sys.modules["scipy"] = None  # type: ignore[assignment]  # absent: trimesh goes without
    sys.modules["pyrender.viewer"] = types.ModuleType("pyrender.viewer")
    sys.modules["pyrender.viewer"].Viewer = None  # type: ignore[attr-defined]

import numpy as np  # after the lines above, which decide what these load
import OpenGL.contextdata
import pyrender
import trimesh

# The stage of harness.render.stage, restated.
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
    every call with OSMesa; key it on the address instead (see harness.render.renderer)."""
    original = OpenGL.contextdata.getContext

    def get_context(context: Any = None) -> Any:
        handle = original(context)
        return handle if isinstance(handle, int) else ctypes.cast(handle, ctypes.c_void_p).value

    OpenGL.contextdata.getContext = get_context


def read_back_directly(offscreen: Any) -> None:
    """harness.render.readback, restated: glReadPixels into arrays of our own, and pyrender's
    depth arithmetic on the box that holds the drawn pixels (this stage's camera has a
    far plane)."""
    from OpenGL import GL, images

    def read_pixels(width: int, height: int, kind: int, shape: Any, dtype: Any, of: int) -> Any:
        pixels = np.empty(shape, dtype)
        images.setupDefaultTransferMode()
        images.rankPacking(3)
        GL.glReadPixels(0, 0, width, height, kind, of, pixels)
        return pixels

    def read_color_buf(self: Any) -> Any:
        width, height = self.viewport_width, self.viewport_height
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        GL.glReadBuffer(GL.GL_FRONT)
        color = read_pixels(
            width, height, GL.GL_RGB, (height, width, 3), np.uint8, GL.GL_UNSIGNED_BYTE
        )
        return np.flip(color, axis=0)

    def read_depth_buf(self: Any) -> Any:
        width, height = self.viewport_width, self.viewport_height
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        GL.glReadBuffer(GL.GL_FRONT)
        shape = (height, width)
        window = read_pixels(width, height, GL.GL_DEPTH_COMPONENT, shape, np.float32, GL.GL_FLOAT)
        window = np.flip(window, axis=0)
        near, far = self._latest_znear, self._latest_zfar
        drawn = window != 1.0
        depth = np.zeros(shape, np.float32)
        rows = np.flatnonzero(drawn.any(axis=1))
        if rows.size:
            columns = np.flatnonzero(drawn[rows[0] : rows[-1] + 1].any(axis=0))
            box = np.s_[rows[0] : rows[-1] + 1, columns[0] : columns[-1] + 1]
            part = 2.0 * window[box] - 1.0
            part *= far - near
            np.subtract(far + near, part, out=part)
            np.divide(2.0 * near * far, part, out=part)
            np.putmask(part, ~drawn[box], 0.0)
            depth[box] = part
        return depth

    renderer = offscreen._renderer
    renderer.read_color_buf = types.MethodType(read_color_buf, renderer)
    renderer.read_depth_buf = types.MethodType(read_depth_buf, renderer)


def main() -> None:
    # no abbreviations: --lean-imports is read from sys.argv as written, before parsing
    parser = argparse.ArgumentParser(
        description=(__doc__ or "").splitlines()[0], allow_abbrev=False
    )
    parser.add_argument("poses")
    parser.add_argument("--digest", action="store_true")
    parser.add_argument("--direct-readback", action="store_true")
    parser.add_argument("--lean-imports", action="store_true")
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
            if args.direct_readback:
                read_back_directly(stages[size][0])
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

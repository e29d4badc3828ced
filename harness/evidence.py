"""The output folder where ``check`` leaves evidence: actual, golden and diff images.

A failing or missing frame keeps its render whole (colour PNG and depth EXR,
with their hashes) so that ``harness accept --from`` can promote it; a check
keeps the colour of both images and their diff.

:func:`claim_output_folder` is the one guard for every ``--out`` (``check``'s
and ``render``'s): the folder is never inside ``golden/`` nor holds it, and
it is only ever emptied if it is empty or carries the marker file this
module writes, so pointing ``--out`` at a folder of your own is refused
rather than wiped.
"""

from __future__ import annotations

import hashlib
import shutil
from dataclasses import replace
from pathlib import Path

from harness.compare import Tolerance, diff_image
from harness.errors import UsageError
from harness.golden import DEPTH_SUFFIX
from harness.image import RenderedImage
from harness.image_files import write_exr, write_png
from harness.results import Evidence, ImageHashes

MARKER = ".harness-output"


def claim_output_folder(root: Path, *, golden_root: Path) -> None:
    """Refuse ``root`` as an output folder unless emptying it can lose nothing of value."""
    if _inside(root, golden_root):
        raise UsageError(
            f"--out {root}: output is never written inside the golden folder {golden_root}"
        )
    if _inside(golden_root, root):
        raise UsageError(
            f"--out {root}: holds the golden folder {golden_root}; "
            "output goes in a folder of its own"
        )
    if root.is_symlink() or (root.exists() and not root.is_dir()):
        raise UsageError(f"--out {root}: exists and is not a folder")
    if root.is_dir() and any(root.iterdir()) and not (root / MARKER).is_file():
        raise UsageError(
            f"--out {root}: folder is not empty and was not made by harness; "
            "choose another folder or empty it"
        )


def reset_output_folder(root: Path) -> None:
    """Empty the folder (:func:`claim_output_folder` said it is ours) and mark it."""
    if root.is_dir():
        shutil.rmtree(root)
    root.mkdir(parents=True)
    (root / MARKER).write_text("Written by harness; emptied on every run.\n")


class EvidenceFolder:
    def __init__(self, root: Path, *, golden_root: Path) -> None:
        claim_output_folder(root, golden_root=golden_root)
        self.root = root

    def reset(self) -> None:
        """Empty the folder (it is ours) and mark it."""
        reset_output_folder(self.root)

    def frame(
        self,
        scene: str,
        name: str,
        actual: RenderedImage,
        expected: RenderedImage | None,
        tolerance: Tolerance,
    ) -> Evidence:
        """A frame's render, kept so that ``accept`` can promote it.

        ``<scene>/<name>.actual.png`` and ``.actual.depth.exr``, with the
        hashes of their pixels and files; ``.expected.png`` and ``.diff.png``
        when there is a golden to compare with.
        """
        pictures = self.pair(scene, name, actual, expected, tolerance)
        color_path, depth_path = actual_files(self.root, scene, name)
        assert pictures.actual == color_path
        write_exr(depth_path, actual.depth)
        hashes = ImageHashes(
            color_sha256=actual.color_sha256,
            depth_sha256=actual.depth_sha256,
            png_sha256=file_sha256(pictures.actual),
            exr_sha256=file_sha256(depth_path),
        )
        return replace(pictures, actual_depth=depth_path, actual_hashes=hashes)

    def pair(
        self,
        scene: str,
        name: str,
        actual: RenderedImage,
        expected: RenderedImage | None,
        tolerance: Tolerance,
    ) -> Evidence:
        """Write ``<scene>/<name>.actual.png``; ``.expected.png`` and ``.diff.png`` if given."""
        actual_path, _ = actual_files(self.root, scene, name)
        folder = actual_path.parent
        folder.mkdir(parents=True, exist_ok=True)
        write_png(actual_path, actual.color)
        if expected is None:
            return Evidence(actual=actual_path)
        expected_path = folder / f"{name}.expected.png"
        diff_path = folder / f"{name}.diff.png"
        write_png(expected_path, expected.color)
        write_png(diff_path, diff_image(actual, expected, tolerance))
        return Evidence(golden=expected_path, actual=actual_path, diff=diff_path)


def actual_files(root: Path, scene: str, name: str) -> tuple[Path, Path]:
    """Where a frame's render is kept under ``root``: its colour PNG and its depth EXR."""
    folder = root / scene
    return folder / f"{name}.actual.png", folder / f"{name}.actual{DEPTH_SUFFIX}"


def file_sha256(path: Path) -> str:
    """SHA-256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _inside(path: Path, folder: Path) -> bool:
    return path.resolve().is_relative_to(folder.resolve())

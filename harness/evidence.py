"""The output folder where ``check`` leaves evidence: actual, golden and diff images.

It is never inside ``golden/``.  A folder is only ever emptied if it carries
the marker file this module writes, so pointing ``--out`` at a folder of
your own is refused rather than wiped.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from harness.compare import Tolerance, diff_image
from harness.errors import UsageError
from harness.image import RenderedImage
from harness.image_files import write_png
from harness.results import Evidence

MARKER = ".harness-output"


class EvidenceFolder:
    def __init__(self, root: Path, *, golden_root: Path) -> None:
        if _inside(root, golden_root):
            raise UsageError(
                f"--out {root}: evidence is never written inside the golden folder {golden_root}"
            )
        if root.exists() and not root.is_dir():
            raise UsageError(f"--out {root}: exists and is not a folder")
        if root.is_dir() and any(root.iterdir()) and not (root / MARKER).exists():
            raise UsageError(
                f"--out {root}: folder is not empty and was not made by harness; "
                "choose another folder or empty it"
            )
        self.root = root

    def reset(self) -> None:
        """Empty the folder (it is ours) and mark it."""
        if self.root.is_dir():
            shutil.rmtree(self.root)
        self.root.mkdir(parents=True)
        (self.root / MARKER).write_text("Written by harness check; emptied on every run.\n")

    def frame(
        self,
        scene: str,
        name: str,
        actual: RenderedImage,
        expected: RenderedImage | None,
        tolerance: Tolerance,
    ) -> Evidence:
        """Write ``<scene>/<name>.actual.png``; ``.expected.png`` and ``.diff.png`` if given."""
        folder = self.root / scene
        folder.mkdir(parents=True, exist_ok=True)
        actual_path = folder / f"{name}.actual.png"
        write_png(actual_path, actual.color)
        if expected is None:
            return Evidence(actual=actual_path)
        expected_path = folder / f"{name}.expected.png"
        diff_path = folder / f"{name}.diff.png"
        write_png(expected_path, expected.color)
        write_png(diff_path, diff_image(actual, expected, tolerance))
        return Evidence(golden=expected_path, actual=actual_path, diff=diff_path)


def _inside(path: Path, folder: Path) -> bool:
    return path.resolve().is_relative_to(folder.resolve())

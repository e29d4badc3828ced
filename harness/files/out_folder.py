"""Claiming an output folder (``--out``, ``--harness-out``) and emptying it.

:func:`claim_output_folder` is the one guard for every ``--out`` (``check``'s
and ``render``'s, the plugin's ``--harness-out``): the folder is never inside
``golden/`` nor holds it, and it is only ever emptied if it is empty or
carries the marker file :func:`reset_output_folder` writes, so pointing
``--out`` at a folder of your own is refused rather than wiped.  Imports
nothing heavy: an xdist controller claims ``--harness-out`` before any
worker starts.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from harness.errors import UsageError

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


def _inside(path: Path, folder: Path) -> bool:
    return path.resolve().is_relative_to(folder.resolve())

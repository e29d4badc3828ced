"""The output folder where ``check`` leaves evidence: actual, golden and diff images.

In: the run's ``--out`` folder, claimed (:mod:`harness.files.out_folder`), and the images
of the frames and checks it is given; out: the files, and the
:class:`~harness.results.model.Evidence` that names them in ``results.json``.  A frame's
render is kept whole, so that ``harness accept --from`` can promote it; the other
pictures are written on the byte thread, complete after :meth:`EvidenceFolder.finish`.
"""

from __future__ import annotations

import hashlib
import os
import weakref
from collections.abc import Callable
from concurrent.futures import Future, wait
from dataclasses import replace
from functools import partial
from pathlib import Path

from harness.files.image_files import write_exr, write_png
from harness.files.out_folder import claim_output_folder, reset_output_folder
from harness.judge.compare import PixelClasses, diff_image
from harness.render import background
from harness.render.image import RenderedImage
from harness.results.model import Evidence, ImageHashes
from harness.results.report.files import write_rgb
from harness.scene.tolerance import Tolerance
from harness.store.golden import DEPTH_SUFFIX


class EvidenceFolder:
    def __init__(self, root: Path, *, golden_root: Path) -> None:
        claim_output_folder(root, golden_root=golden_root)
        self.root = root
        # the file each image's colour went to this run, while the image lives
        self._written: weakref.WeakKeyDictionary[RenderedImage, Path] = weakref.WeakKeyDictionary()
        self._jobs: list[Future[None]] = []  # pictures being written on the byte thread

    def reset(self) -> None:
        """Empty the folder (it is ours) and mark it."""
        self.finish()
        self._written.clear()
        reset_output_folder(self.root)

    def finish(self) -> None:
        """Wait until every picture asked for is written (or failed); raise the first failure."""
        jobs, self._jobs = self._jobs, []
        wait(jobs)
        for job in jobs:
            job.result()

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
        hashes of their pixels and files; ``.expected.png``,
        ``.expected.depth.exr`` and ``.diff.png`` when there is a golden to
        compare with, so that the out folder alone (a downloaded CI artifact)
        shows the depth difference too.
        """
        color_path, depth_path = actual_files(self.root, scene, name)
        color_path.parent.mkdir(parents=True, exist_ok=True)
        write_png(color_path, actual.color)
        write_exr(depth_path, actual.depth)
        hashes = ImageHashes(
            color_sha256=actual.color_sha256,
            depth_sha256=actual.depth_sha256,
            png_sha256=file_sha256(color_path),
            exr_sha256=file_sha256(depth_path),
        )
        kept = Evidence(actual=color_path, actual_depth=depth_path, actual_hashes=hashes)
        if expected is None:
            return kept
        golden, diff = self._against(color_path.parent, name, actual, expected, tolerance)
        write_exr(color_path.parent / f"{name}.expected{DEPTH_SUFFIX}", expected.depth)
        return replace(kept, golden=golden, diff=diff)

    def pair(
        self,
        scene: str,
        name: str,
        actual: RenderedImage,
        expected: RenderedImage | None,
        tolerance: Tolerance,
        classes: PixelClasses | None = None,
    ) -> Evidence:
        """Write ``<scene>/<name>.actual.png``; ``.expected.png`` and ``.diff.png`` if given
        (from ``classes``, the pair's :func:`~harness.judge.compare.classify`, if at hand)."""
        actual_path, _ = actual_files(self.root, scene, name)
        self._picture(actual_path, actual)
        if expected is None:
            return Evidence(actual=actual_path)
        golden, diff = self._against(actual_path.parent, name, actual, expected, tolerance, classes)
        return Evidence(golden=golden, actual=actual_path, diff=diff)

    def _against(
        self,
        folder: Path,
        name: str,
        actual: RenderedImage,
        expected: RenderedImage,
        tolerance: Tolerance,
        classes: PixelClasses | None = None,
    ) -> tuple[Path, Path]:
        """Write ``<name>.expected.png`` and ``<name>.diff.png`` in ``folder``."""
        expected_path = folder / f"{name}.expected.png"
        diff_path = folder / f"{name}.diff.png"
        self._picture(expected_path, expected)
        self._write(partial(_write_diff, diff_path, actual, expected, tolerance, classes))
        return expected_path, diff_path

    def _picture(self, path: Path, image: RenderedImage) -> None:
        """Write ``image``'s colour to ``path``, linking the file it went to before if any."""
        earlier = self._written.get(image)
        if earlier is None:
            self._written[image] = path
            self._write(partial(write_rgb, path, image.color))
        else:  # the byte thread runs jobs in order: the earlier file is written by then
            self._write(partial(_link_or_write, earlier, path, image))

    def _write(self, job: Callable[[], None]) -> None:
        self._jobs.append(background.submit(job))


def _write_diff(
    path: Path,
    actual: RenderedImage,
    expected: RenderedImage,
    tolerance: Tolerance,
    classes: PixelClasses | None,
) -> None:
    write_rgb(path, diff_image(actual, expected, tolerance, classes))


def _link_or_write(earlier: Path, path: Path, image: RenderedImage) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        os.link(earlier, path)
    except OSError:  # no hard links here (or the first file is gone): write it again
        write_rgb(path, image.color)


def actual_files(root: Path, scene: str, name: str) -> tuple[Path, Path]:
    """Where a frame's render is kept under ``root``: its colour PNG and its depth EXR."""
    folder = root / scene
    return folder / f"{name}.actual.png", folder / f"{name}.actual{DEPTH_SUFFIX}"


def file_sha256(path: Path) -> str:
    """SHA-256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()

"""Evaluating a scene's checks (agree, differ, measure) as the scene's frames render.

Each check is due once the later of its two frames has rendered; an image is
held only until the last check that needs it has been evaluated, so memory
does not grow with the number of frames.  A failing or measured check keeps
both images and their diff as evidence.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import numpy as np

from harness.geometry import matrices
from harness.geometry.types import FloatArray
from harness.judge.compare import compare
from harness.render.image import RenderedImage
from harness.render.renderer import RenderedFrame
from harness.results.model import CheckResult, Evidence, Status
from harness.run.evidence import EvidenceFolder
from harness.scene.scene import Expect, ImageRef, ResolvedCheck, Scene


class CheckBook:
    """Evaluates a scene's checks as soon as both of their frames have been rendered."""

    def __init__(self, scene: Scene, evidence: EvidenceFolder | None) -> None:
        self.scene, self.evidence = scene, evidence
        order = {frame.name: index for index, frame in enumerate(scene.frames)}
        self.due: dict[str, list[ResolvedCheck]] = {}
        for check in scene.resolved_checks:
            later = max(check.first.frame, check.second.frame, key=order.__getitem__)
            self.due.setdefault(later, []).append(check)
        self.uses: Counter[ImageRef] = Counter(
            r for c in scene.resolved_checks for r in (c.first, c.second)
        )
        self.images: dict[ImageRef, RenderedImage] = {}
        self.transforms: dict[ImageRef, FloatArray] = {}
        self.done: dict[str, str] = {}  # frame -> error ("" when it rendered)

    def add(self, rendered: RenderedFrame) -> list[CheckResult]:
        """Take a rendered frame; return the results of the checks it completes."""
        name = rendered.frame.name
        self.done[name] = rendered.error
        for representation, image in rendered.images.items():
            ref = ImageRef(name, representation)
            if self.uses[ref]:
                self.images[ref] = image
                self.transforms[ref] = rendered.transforms[representation]
        results = []
        for check in self.due.pop(name, []):
            results.append(self._evaluate(check))
            for ref in (check.first, check.second):
                self.uses[ref] -= 1
                if not self.uses[ref]:
                    self.images.pop(ref, None)
                    self.transforms.pop(ref, None)
        return results

    def _evaluate(self, check: ResolvedCheck) -> CheckResult:
        tolerance = self.scene.agreement_tolerance
        result = CheckResult(  # a failure until shown otherwise
            scene=self.scene.name,
            first=check.first,
            second=check.second,
            expect=check.expect,
            status=Status.ERROR,
            tolerance=tolerance,
        )
        broken = [self.done[r.frame] for r in (check.first, check.second) if self.done[r.frame]]
        if broken:
            return replace(result, message=f"not rendered: {broken[0]}")
        first, second = self.images[check.first], self.images[check.second]
        result = replace(result, rotation_gap_deg=self._rotation_gap_deg(check))
        identical = first.same_pixels(second)
        if identical and check.expect == Expect.AGREE:
            return replace(result, status=Status.PASS, identical=True)
        comparison = compare(second, first, tolerance)
        status = {
            Expect.AGREE: Status.PASS if comparison.passed else Status.FAIL,
            Expect.DIFFER: Status.FAIL if comparison.passed else Status.PASS,
            Expect.MEASURE: Status.MEASURED,
        }[check.expect]
        message = {
            Expect.AGREE: "; ".join(comparison.reasons),
            Expect.DIFFER: "render alike, but must differ" if comparison.passed else "",
            Expect.MEASURE: "",
        }[check.expect]
        evidence = Evidence()
        if status in (Status.FAIL, Status.MEASURED) and self.evidence is not None:
            name = f"{_file_label(check.first)}__vs__{_file_label(check.second)}"
            evidence = self.evidence.pair(
                self.scene.name, name, second, first, tolerance, comparison.classes
            )
        return replace(
            result,
            status=status,
            message=message,
            identical=identical,
            metrics=comparison.metrics,
            evidence=evidence,
        )

    def _rotation_gap_deg(self, check: ResolvedCheck) -> float:
        """The angle, in degrees, of the rotation taking one image's orientation to the other's."""
        first = self.transforms[check.first][:3, :3]
        second = self.transforms[check.second][:3, :3]
        return float(np.rad2deg(matrices.rotation_angle(first.T @ second)))


def _file_label(ref: ImageRef) -> str:
    return f"{ref.frame}.{ref.representation}"

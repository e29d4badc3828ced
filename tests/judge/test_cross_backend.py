"""harness.judge.cross_backend: the rule that judges EGL renders against OSMesa goldens.

The EGL renders come from a process of its own: PyOpenGL's platform is
fixed at its first import, and this process renders with OSMesa.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from harness.judge.cross_backend import (
    DEFAULT_RULE,
    LARGEST_SAMPLE_OFFSET_PX,
    CrossRasterizerRule,
    compare_across,
    edge_band,
    fit_offset,
)
from harness.render.image import RenderedImage
from harness.scene.tolerance import Tolerance
from harness.store.golden import GoldenStore
from tests.conftest import ROOT


def square(depth_of: float = 5.0) -> RenderedImage:
    """A 10×10 square on black, 32×32, depth sloping along x by 1e-3 a pixel."""
    color = np.zeros((32, 32, 3), np.uint8)
    depth = np.zeros((32, 32), np.float32)
    color[10:20, 10:20] = (200, 50, 50)
    columns = np.arange(32, dtype=np.float32)[None, :]
    depth[10:20, 10:20] = (depth_of + 1e-3 * columns).repeat(32, axis=0)[10:20, 10:20]
    return RenderedImage(color=color, depth=depth)


def test_the_band_is_the_silhouette_grown_by_a_pixel() -> None:
    band = edge_band(square(), color_threshold=8)
    rows, columns = np.nonzero(band)
    assert (rows.min(), rows.max(), columns.min(), columns.max()) == (8, 21, 8, 21)
    assert not band[12:18, 12:18].any()  # the inside of the face is compared


def test_a_depth_step_within_one_colour_is_an_edge() -> None:
    image = square()
    image.depth[10:20, 15:20] += 0.5  # the right half stands back: a step, same colour
    band = edge_band(image, color_threshold=8, rule=CrossRasterizerRule(band_px=0))
    assert band[15, 14]
    assert band[15, 15]
    assert not band[15, 12]


def test_the_offset_fit_finds_the_sample_and_stays_on_the_disc() -> None:
    rng = np.random.default_rng(0)
    gradient = rng.normal(size=(200, 2)) * 1e-3
    sample = np.array([-0.125, 0.375])
    np.testing.assert_allclose(fit_offset(gradient, gradient @ sample, 0.4), sample, atol=1e-12)
    parallel = np.outer(rng.normal(size=200), (1.0, 2.0)) * 1e-3  # one face: one direction
    fitted = fit_offset(parallel, parallel @ sample, LARGEST_SAMPLE_OFFSET_PX)
    assert np.hypot(*fitted) <= LARGEST_SAMPLE_OFFSET_PX + 1e-9
    np.testing.assert_allclose(parallel @ fitted, parallel @ sample, atol=1e-9)
    target = gradient @ np.array([3.0, 0.0])  # far outside: the best point of the circle
    far = fit_offset(gradient, target, 0.4)
    assert np.hypot(*far) == pytest.approx(0.4)
    circle = 0.4 * np.stack([np.cos(t := np.linspace(0, 2 * np.pi, 720)), np.sin(t)], axis=-1)
    misfit = np.linalg.norm(target[:, None] - gradient @ circle.T, axis=0)
    assert np.linalg.norm(target - gradient @ far) <= misfit.min() + 1e-12


def test_a_sub_pixel_sample_offset_passes_and_a_tilt_does_not() -> None:
    golden = square()
    shifted = square()  # the same face sampled 0.375 px to the right
    shifted.depth[10:20, 10:20] += np.float32(0.375e-3)
    shifted.color[10:20, 20] = (100, 25, 25)  # and an MSAA-blended edge column
    assert compare_across(shifted, golden, Tolerance()).passed
    tilted = square()
    tilted.depth[10:20, 10:20] += np.linspace(0, 2e-4, 10, dtype=np.float32)[:, None]
    verdict = compare_across(tilted, golden, Tolerance())
    assert not verdict.passed
    assert "beyond one sub-pixel sample offset" in verdict.reasons[0]
    inside = square()
    inside.color[14, 14] = (0, 0, 0)  # a changed pixel inside a face
    assert "away from the golden's edges" in compare_across(inside, golden, Tolerance()).reasons[0]


def test_edge_differences_are_capped() -> None:
    golden = square()
    blurred = square()
    blurred.color[9:21, 9:21][~np.pad(np.ones((10, 10), bool), 1)] = (90, 20, 20)
    rule = CrossRasterizerRule(max_band_fraction=0.01)  # 10 pixels of 1024
    verdict = compare_across(blurred, golden, Tolerance(), rule)
    assert verdict.reasons == ("44 edge pixels differ (> 10, cross-rasterizer)",)


EGL_PROBE = """
import json, sys
from pathlib import Path
import numpy as np
from harness.geometry import matrices
from harness.cli import main
from harness.store.golden import GoldenStore
from harness.scene.loader import load_suite
from harness.render.renderer import RenderedFrame, shared_renderer
from harness.run.runner import judge_frame
from harness.store.variants import choose

root, out = Path(sys.argv[1]), sys.argv[2]
status = main(["check", "spin", "double_cover", "--backend", "egl", "--out", out,
               "--scenes", str(root / "scenes"), "--golden", str(root / "golden")])
renderer = shared_renderer("egl")
store = GoldenStore(root / "golden")
caught = []
for loaded in load_suite(root / "scenes").scenes:
    scene = loaded.scene
    judging = choose(store, scene.name, "egl")
    for frame in scene.frames[::7]:
        primary = frame.representations[0]
        pose = frame.transforms()[primary]
        for axis in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
            turn = matrices.matrix_from_axis_angle(axis, 0.2, degrees=True)
            image = renderer.render(matrices.rotation_about(turn, frame.pivot) @ pose,
                                    frame.pivot, scene.size)
            result = judge_frame(scene, RenderedFrame(frame=frame, images={primary: image}),
                                 judging.store, judging.manifest, None, rule=judging.rule)
            caught.append(result.status == "fail")
import shutil
copy = Path(out) / "copy"
(copy / "scenes").mkdir(parents=True)
shutil.copy(root / "scenes" / "double_cover.py", copy / "scenes")
shutil.copytree(root / "golden" / "double_cover", copy / "golden" / "double_cover")
where = ["--scenes", str(copy / "scenes"), "--golden", str(copy / "golden")]
made = main(["update", "--variant", "--backend", "egl", *where])
variant = main(["check", "--backend", "egl", "--out", str(copy / "out"), *where])
frames = json.loads((copy / "out" / "results.json").read_text())["scenes"][0]["frames"]
print(json.dumps({"status": status, "caught": caught, "made": made, "variant": variant,
                  "strict_fast": [f["fast_path"] and f["cross_rule"] is None for f in frames]}))
"""


@pytest.mark.slow
def test_egl_passes_the_osmesa_goldens_catches_a_fifth_of_a_degree_and_keeps_a_variant(
    tmp_path: Path,
) -> None:
    run = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(EGL_PROBE), str(ROOT), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads(run.stdout.splitlines()[-1])
    assert report["status"] == 0, run.stdout[-3000:]
    assert len(report["caught"]) > 40
    assert all(report["caught"])
    notes = [line for line in run.stdout.splitlines() if "cross-rasterizer rule:" in line]
    assert sorted(line.split(":")[0] for line in notes) == ["NOTE    double_cover", "NOTE    spin"]
    results = json.loads((tmp_path / "results.json").read_text())
    frames = [f for s in results["scenes"] for f in s["frames"]]
    assert len(frames) == 54
    assert all(f["cross_rule"] == DEFAULT_RULE.to_dict() for f in frames)
    # an EGL variant, made on purpose, judges EGL strictly and bit for bit
    assert (report["made"], report["variant"]) == (0, 0)
    assert report["strict_fast"] == [True] * 6
    assert "judged against the egl variant" in run.stdout


def test_the_committed_goldens_record_osmesa(store: GoldenStore) -> None:
    """The rule above is needed because of this; a change here changes what check does."""
    manifest = store.manifest("spin")
    assert manifest is not None
    assert manifest.provenance["backend"] == "osmesa"

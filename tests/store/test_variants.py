"""harness.store.variants: which goldens judge a render, and by which rule."""

from __future__ import annotations

import json

import pytest

from harness.cli import main
from harness.judge.cross_backend import DEFAULT_RULE
from harness.store.golden import GoldenStore
from harness.store.variants import choose, variant_store
from tests.conftest import Project


def made_with(project: Project, backend: str) -> None:
    """Pretend the shared goldens of ``tiny`` were made with ``backend``."""
    path = project.golden / "tiny" / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["provenance"]["backend"] = backend
    path.write_text(json.dumps(manifest))


def test_the_backend_that_made_the_goldens_is_judged_strictly(project: Project) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    judging = choose(GoldenStore(project.golden), "tiny", "osmesa")
    assert judging.rule is None
    assert judging.notes == ()
    assert judging.store.root == project.golden


def test_another_backend_is_judged_by_the_declared_rule(project: Project) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    made_with(project, "egl")
    judging = choose(GoldenStore(project.golden), "tiny", "osmesa")
    assert judging.rule == DEFAULT_RULE
    assert judging.notes == (
        f"goldens made with egl, rendered with osmesa: {DEFAULT_RULE.summary()}",
    )


def test_update_variant_keeps_its_own_goldens_and_check_uses_them(
    capsys: pytest.CaptureFixture[str], project: Project
) -> None:
    project.write_scene("tiny")
    assert main(["update", *project.args()]) == 0
    made_with(project, "egl")  # the shared goldens now belong to another backend
    shared = project.snapshot()
    assert main(["update", "--variant", "--backend", "osmesa", *project.args()]) == 0
    variant = variant_store(GoldenStore(project.golden), "osmesa").scene_dir("tiny")
    assert variant == project.golden / "@osmesa" / "tiny"
    assert sorted(p.name for p in variant.iterdir())[-1] == "manifest.json"
    assert {k: v for k, v in project.snapshot().items() if not k.startswith("@")} == shared
    capsys.readouterr()
    assert main(["check", "--backend", "osmesa", *project.args("--out", str(project.out))]) == 0
    out = capsys.readouterr().out
    assert f"NOTE    tiny: judged against the osmesa variant {variant}" in out
    assert "cross-rasterizer" not in out
    results = json.loads((project.out / "results.json").read_text())
    assert all(f["cross_rule"] is None and f["fast_path"] for f in results["scenes"][0]["frames"])


def test_a_full_update_never_takes_a_variant_for_a_removed_scene(project: Project) -> None:
    project.write_scene("tiny")
    assert main(["update", "--variant", "--backend", "osmesa", *project.args()]) == 0
    assert main(["update", *project.args()]) == 0
    assert (project.golden / "@osmesa" / "tiny" / "manifest.json").is_file()

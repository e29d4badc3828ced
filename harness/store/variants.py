"""Which goldens judge a render, and by which rule: per-backend variants and the cross rule.

``check`` on backend B judges a scene against its B variant (``golden/@B/<scene>/``, made
only on purpose by ``harness update --backend B --variant``) by the strict rule, if it
has one; else against the shared goldens (``golden/<scene>/``), by the strict rule if B
made them and by the declared :mod:`cross-rasterizer rule <harness.judge.cross_backend>`
if not.  Why variants are opt-in: ``docs/internals.md``, "The cross-rasterizer rule".
"""

from __future__ import annotations

from dataclasses import dataclass

from harness.errors import GoldenError
from harness.judge.cross_backend import DEFAULT_RULE, CrossRasterizerRule
from harness.store.golden import GoldenStore, Manifest

VARIANT_PREFIX = "@"


def variant_store(store: GoldenStore, backend: str) -> GoldenStore:
    """The goldens ``backend`` keeps for itself, inside ``store``'s tree."""
    return GoldenStore(store.root / f"{VARIANT_PREFIX}{backend}")


@dataclass(frozen=True, kw_only=True)
class Judging:
    """The goldens a scene is judged against, their manifest, and the rule."""

    store: GoldenStore
    manifest: Manifest | None
    rule: CrossRasterizerRule | None  # None: the strict rule, the scene's tolerance alone
    notes: tuple[str, ...] = ()  # said once per scene: the variant or the rule in use
    problem: str = ""  # why the manifest could not be read


def choose(store: GoldenStore, scene: str, backend: str) -> Judging:
    """How ``scene`` rendered on ``backend`` is judged."""
    variant = variant_store(store, backend)
    if variant.scene_dir(scene).is_dir():
        manifest, problem = _manifest(variant, scene)
        where = f"judged against the {backend} variant {variant.scene_dir(scene)}"
        return Judging(store=variant, manifest=manifest, rule=None, notes=(where,), problem=problem)
    manifest, problem = _manifest(store, scene)
    made_by = str(manifest.provenance.get("backend", "")) if manifest else ""
    if made_by in ("", backend):
        return Judging(store=store, manifest=manifest, rule=None, problem=problem)
    rule = f"goldens made with {made_by}, rendered with {backend}: {DEFAULT_RULE.summary()}"
    return Judging(store=store, manifest=manifest, rule=DEFAULT_RULE, notes=(rule,))


def _manifest(store: GoldenStore, scene: str) -> tuple[Manifest | None, str]:
    try:
        return store.manifest(scene), ""
    except GoldenError as exc:
        return None, str(exc)

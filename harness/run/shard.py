"""The digest of the goldens a run judged against, so that shards judged against
different goldens are not merged as one run (the shards themselves:
:mod:`harness.results.work`)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path

from harness.store.golden import MANIFEST, GoldenStore
from harness.store.variants import VARIANT_PREFIX


def goldens_digest(store: GoldenStore, scenes: Sequence[str]) -> str:
    """SHA-256 over each scene's name and the bytes of its manifest (absent: empty), then
    over each backend variant of it that exists (``@backend/scene``, :mod:`harness.store.variants`),
    so shards judged against different variants do not pass for one run."""
    variants = sorted(p.name for p in store.root.glob(f"{VARIANT_PREFIX}*") if p.is_dir())
    digest = hashlib.sha256()
    for scene in sorted(scenes):
        digest.update(json.dumps([scene, _manifest_sha256(store.root / scene)]).encode())
        for variant in variants:
            folder = store.root / variant / scene
            if folder.is_dir():
                entry = [f"{variant}/{scene}", _manifest_sha256(folder)]
                digest.update(json.dumps(entry).encode())
    return digest.hexdigest()


def _manifest_sha256(folder: Path) -> str:
    try:
        data = (folder / MANIFEST).read_bytes()
    except OSError:
        data = b""
    return hashlib.sha256(data).hexdigest()

"""pytest-xdist's scheduling of the plugin's tests by work unit (``-n N``).

In: the ``{test id: group}`` map each worker writes as it collects (:func:`write_groups`),
a frame's group being its work unit (:mod:`harness.run.units`), or its scene when
updating; out: :class:`UnitScheduling`, xdist's ``loadgroup`` with those groups, read once
every worker has collected, so that ids stay ``test_golden[scene/frame]``.  Imported
only under xdist (``write_groups`` by a worker, which has it too).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from xdist.scheduler import LoadGroupScheduling


class UnitScheduling(LoadGroupScheduling):  # type: ignore[misc]  # xdist ships no types
    """``loadgroup`` scheduling that takes a harness test's group from ``groups``, the file
    its workers wrote."""

    def __init__(self, config: Any, log: Any = None, *, groups: Path) -> None:
        super().__init__(config, log)
        self.groups_file = groups
        self._groups: dict[str, str] | None = None

    def _split_scope(self, nodeid: str) -> str:
        if self._groups is None:
            self._groups = read_groups(self.groups_file)
        group = self._groups.get(nodeid)
        return f"harness:{group}" if group else str(super()._split_scope(nodeid))


def write_groups(path: Path, groups: dict[str, str]) -> None:
    """Write ``{test id: group}`` atomically (workers write the same file at once)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(dir=path.parent, prefix=".groups-", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as stream:
        json.dump(groups, stream)
    os.replace(temporary, path)


def read_groups(path: Path) -> dict[str, str]:
    """The map :func:`write_groups` wrote; empty when no worker collected a harness test."""
    try:
        values = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(values, dict):
        return {}
    return {str(k): str(v) for k, v in values.items()}

"""pytest-xdist's scheduling of the plugin's tests by work unit (``-n N``).

A frame's test id carries its group after an ``@`` inside its brackets,
``test_golden[scene/frame@group]`` (:mod:`harness.pytest_plugin.plugin` makes
them so in a worker that schedules by group): the group is the frame's work
unit (:mod:`harness.run.units`), or its scene when updating.  xdist's own
``loadgroup`` reads a group only from an ``@`` after the brackets, which its
workers append to the id from ``xdist_group`` marks; with pytest 9 that
append no longer takes (xdist 3.8 sets an attribute pytest stopped
reading), so every test would be its own group and a unit's frames could
land on two workers.  Other tests are grouped as ``loadgroup`` groups them.

Imported only by an xdist controller: it needs xdist.
"""

from __future__ import annotations

import re

from xdist.scheduler import LoadGroupScheduling

from harness.scene.names import NAME


class UnitScheduling(LoadGroupScheduling):  # type: ignore[misc]  # xdist ships no types
    """``loadgroup`` scheduling that also reads a group from inside a test id's brackets."""

    def _split_scope(self, nodeid: str) -> str:
        return group_of(nodeid) or super()._split_scope(nodeid)


def group_of(nodeid: str) -> str | None:
    """The group of ``…[scene/frame@group]``; ``None`` for an id of any other shape (an
    ``@`` in someone else's parameter, ``[a@x.com]``, is not a group)."""
    if not nodeid.endswith("]"):
        return None
    found = _HARNESS_ID.fullmatch(nodeid[nodeid.rfind("[") + 1 : -1])
    return found["group"] if found else None


_HARNESS_ID = re.compile(rf"{NAME}/{NAME}@(?P<group>{NAME}(?:/{NAME})?)")

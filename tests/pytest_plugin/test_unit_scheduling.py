"""pytest_plugin.unit_scheduling: the xdist group of a harness test is read from inside its id."""

from __future__ import annotations

import pytest

from harness.pytest_plugin.unit_scheduling import UnitScheduling, group_of


@pytest.mark.parametrize(
    ("nodeid", "group"),
    [
        ("test_goldens.py::test_golden[linked/f3@linked/f1]", "linked/f1"),
        ("test_goldens.py::test_golden[tiny/a000@tiny]", "tiny"),
        ("test_goldens.py::test_golden[tiny/a000]", None),  # serial ids carry no group
        ("test_goldens.py::test_golden[tiny/a000@]", None),
        ("test_x.py::test_y", None),
        ("test_x.py::test_y@mark", None),  # xdist's own form: left to loadgroup
        ("test_mail.py::test_send[a@x.com]", None),  # someone else's parameter
        ("test_mail.py::test_send[to/a@x.com]", None),
    ],
)
def test_the_group_is_what_follows_the_last_at_inside_the_brackets(
    nodeid: str, group: str | None
) -> None:
    assert group_of(nodeid) == group


def test_frames_of_one_unit_share_a_scope_and_other_tests_keep_loadgroup_s() -> None:
    scheduling = UnitScheduling.__new__(UnitScheduling)  # _split_scope reads no state
    scopes = [
        scheduling._split_scope(nodeid)
        for nodeid in (
            "t.py::test_golden[linked/f1@linked/f1]",
            "t.py::test_golden[linked/f3@linked/f1]",
            "t.py::test_golden[linked/f2@linked/f2]",
            "t.py::test_other@named",
            "t.py::test_plain",
        )
    ]
    assert scopes == ["linked/f1", "linked/f1", "linked/f2", "named", "t.py::test_plain"]

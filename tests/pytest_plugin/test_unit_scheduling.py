"""pytest_plugin.unit_scheduling: a harness test's xdist group comes from the file its
workers wrote, so that its id carries no group."""

from __future__ import annotations

from pathlib import Path

from harness.pytest_plugin.unit_scheduling import UnitScheduling, read_groups, write_groups


def scheduling(groups: Path) -> UnitScheduling:
    made = UnitScheduling.__new__(UnitScheduling)  # _split_scope reads only these
    made.groups_file, made._groups = groups, None
    return made


def test_frames_of_one_unit_share_a_scope_and_other_tests_keep_loadgroup_s(
    tmp_path: Path,
) -> None:
    groups = tmp_path / ".workers" / "groups.json"
    write_groups(
        groups,
        {
            "t.py::test_golden[linked/f1]": "linked/f1",
            "t.py::test_golden[linked/f3]": "linked/f1",
            "t.py::test_golden[linked/f2]": "linked/f2",
        },
    )
    write_groups(groups, read_groups(groups))  # a second worker writes the same map
    scopes = [
        scheduling(groups)._split_scope(nodeid)
        for nodeid in (
            "t.py::test_golden[linked/f1]",
            "t.py::test_golden[linked/f3]",
            "t.py::test_golden[linked/f2]",
            "t.py::test_other@named",
            "t.py::test_plain",
        )
    ]
    assert scopes[0] == scopes[1] != scopes[2]
    assert scopes[3:] == ["named", "t.py::test_plain"]
    assert sorted(p.name for p in groups.parent.iterdir()) == ["groups.json"]


def test_without_the_file_every_test_is_scheduled_as_loadgroup_does(tmp_path: Path) -> None:
    assert read_groups(tmp_path / "absent.json") == {}
    (tmp_path / "bad.json").write_text("[1, 2]")
    assert read_groups(tmp_path / "bad.json") == {}
    scope = scheduling(tmp_path / "absent.json")._split_scope("t.py::test_golden[tiny/a000]")
    assert scope == "t.py::test_golden[tiny/a000]"

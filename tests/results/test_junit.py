"""harness.results.junit: JUnit XML of a run, valid whatever characters its names hold."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from harness.results.junit import junit_xml
from harness.results.model import RunResult, SceneResult


def test_a_broken_script_whose_name_holds_a_control_character_stays_valid_xml() -> None:
    broken = SceneResult(scene="bad\nname\x1b", script="scenes/bad\nname\x1b.py", error="boom\x07")
    xml = junit_xml(RunResult(command="check", scenes=(broken,), provenance=None))
    case = ET.fromstring(xml).find("testsuite/testcase")
    assert case is not None
    assert case.get("name") == "bad\\nname\\x1b"
    error = case.find("error")
    assert error is not None
    assert error.get("message") == "boom\\x07"

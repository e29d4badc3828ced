"""JUnit XML of a run (``--junit PATH``), as the pytest plugin's reads in CI.

One ``testcase`` per frame (``classname`` the scene) and per check, and one errored case
named after each script that did not load; a failing or missing frame or check is a
``failure``, an error an ``error``.  Metrics are ``property`` elements (the convention of
pytest's ``record_property``); evidence paths are ``[[ATTACHMENT|path]]`` lines in
``system-out``, which Jenkins and GitLab show as attachments.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from harness.errors import printable
from harness.files.atomic import write_text_atomically
from harness.results.model import CheckResult, FrameResult, RunResult, Status


def junit_xml(run: RunResult) -> str:
    cases: list[ET.Element] = []
    for scene in run.scenes:
        if scene.error and not scene.frames:
            name = printable(scene.scene)  # a broken script's name is its file's: any characters
            case = ET.Element("testcase", classname=name, name=name)
            ET.SubElement(case, "error", message=printable(scene.error))
            cases.append(case)
        cases += [_case(scene.scene, frame.frame, frame) for frame in scene.frames]
        cases += [
            _case(scene.scene, check.label.partition(": ")[2], check) for check in scene.checks
        ]
    suite = ET.Element(
        "testsuite",
        name=f"harness {run.command}",
        tests=str(len(cases)),
        failures=str(sum(c.find("failure") is not None for c in cases)),
        errors=str(sum(c.find("error") is not None for c in cases)),
    )
    suite.extend(cases)
    root = ET.Element("testsuites")
    root.append(suite)
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _case(scene: str, name: str, result: FrameResult | CheckResult) -> ET.Element:
    case = ET.Element("testcase", classname=scene, name=name)
    properties = ET.SubElement(case, "properties")
    ET.SubElement(properties, "property", name="status", value=str(result.status))
    if result.metrics is not None:
        for key, value in result.metrics.to_dict().items():
            ET.SubElement(properties, "property", name=key, value=str(value))
    if result.status in (Status.FAIL, Status.MISSING):
        ET.SubElement(
            case, "failure", message=result.message or str(result.status)
        ).text = result.line()
    elif result.status == Status.ERROR:
        ET.SubElement(case, "error", message=result.message).text = result.line()
    paths = list(result.evidence.paths().values())
    if paths:
        out = ET.SubElement(case, "system-out")
        out.text = "".join(f"[[ATTACHMENT|{Path(p).resolve()}]]\n" for p in paths)
    return case


def write_junit(run: RunResult, path: Path) -> None:
    write_text_atomically(path, junit_xml(run))

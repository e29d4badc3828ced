"""``results.json`` is read back only in the declared shape, one line naming the place."""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from harness.results.reader import ResultsInvalid, read_results_document, validate_results

DATA = Path(__file__).parents[1] / "data"


def golden_document(name: str = "results.json") -> dict[str, Any]:
    """A check's results (every status, a scene that does not load), as ``check`` wrote
    them (``tests/results/test_model.py`` keeps this file equal to what it writes)."""
    document: dict[str, Any] = json.loads((DATA / name).read_text(encoding="utf-8"))
    return document


WORK = {
    "shard": "1/2",
    "out": "out-1",
    "goldens_sha256": "0" * 64,
    "plan": [
        {
            "scene": "alpha",
            "script": "scenes/alpha.py",
            "frames": ["a000", "a040"],
            "units": [{"scene": "alpha", "frames": ["a000"], "renders": 4}],
        }
    ],
    "units": ["alpha/a000"],
    "failures": [],
}


@pytest.mark.parametrize("name", ["results.json", "results-update.json"])
def test_the_documents_the_harness_writes_have_the_declared_shape(name: str) -> None:
    validate_results(golden_document(name), Path(name))


def test_a_document_without_the_optional_keys_or_with_unknown_ones_still_reads() -> None:
    """Keys added to schema 1 after its first release (``line``, ``exempt``,
    ``cross_rule``, ``inputs``, ``accept_command``, ``work``) are optional; unknown
    keys are ignored."""
    document = golden_document()
    del document["summary"], document["work"]
    for scene in document["scenes"]:
        for key in ("line", "exempt", "description"):
            del scene[key]
        for frame in scene["frames"]:
            for key in ("cross_rule", "inputs", "accept_command", "explanation"):
                del frame[key]
    document["something new"] = {"from": "a later harness"}
    validate_results(document, Path("results.json"))


def test_a_work_record_is_read_in_its_shape() -> None:
    document = golden_document()
    document["work"] = copy.deepcopy(WORK)
    validate_results(document, Path("results.json"))
    document["work"]["plan"][0]["units"][0]["frames"] = []
    with pytest.raises(ResultsInvalid) as raised:
        validate_results(document, Path("r.json"))
    assert str(raised.value) == (
        "r.json: not a results file this harness can read "
        "(work.plan[0].units[0].frames: expected at least 1 item(s), found 0)"
    )


def _delete(*path: str | int) -> Callable[[Any], None]:
    def change(document: Any) -> None:
        for key in path[:-1]:
            document = document[key]
        del document[path[-1]]

    return change


def _set(value: object, *path: str | int) -> Callable[[Any], None]:
    def change(document: Any) -> None:
        for key in path[:-1]:
            document = document[key]
        document[path[-1]] = value

    return change


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (_delete("scenes"), "scenes: missing"),
        (_delete("scenes", 1, "frames", 0, "status"), "scenes[1].frames[0].status: missing"),
        (_delete("scenes", 2, "checks", 1, "first"), "scenes[2].checks[1].first: missing"),
        (_delete("scenes", 1, "notes"), "scenes[1].notes: missing"),
        (
            _set("x", "scenes", 1, "frames"),
            "scenes[1].frames: expected an array, found the string 'x'",
        ),
        (_set([], "scenes", 0), "scenes[0]: expected an object, found an array"),
        (
            _set("great", "scenes", 1, "checks", 3, "status"),
            "scenes[1].checks[3].status: expected one of (pass, fail, missing, error, "
            "measured, flaky), found the string 'great'",
        ),
        (_delete("scenes", 1, "frames", 2, "tolerance"), "scenes[1].frames[2].tolerance: missing"),
        (
            _set("x", "scenes", 1, "frames", 1, "tolerance", "max_depth_error"),
            "scenes[1].frames[1].tolerance.max_depth_error: expected a number, "
            "found the string 'x'",
        ),
        (
            _set(12345, "scenes", 1, "frames", 1, "explanation", "inputs_changed"),
            "scenes[1].frames[1].explanation.inputs_changed: expected an array, found a number",
        ),
        (_delete("scenes", 2, "checks", 0, "message"), "scenes[2].checks[0].message: missing"),
        (
            _set({"odd key\n": 1}, "scenes", 1, "exempt"),
            "scenes[1].exempt['odd key\\n']: expected a string, found a number",
        ),
        (
            _set("0.99", "scenes", 1, "frames", 1, "metrics", "ssim"),
            "scenes[1].frames[1].metrics.ssim: expected a number, found the string '0.99'",
        ),
        (
            _delete("scenes", 1, "checks", 6, "metrics", "rms"),
            "scenes[1].checks[6].metrics.rms: missing",
        ),
        (
            _set(7, "scenes", 1, "frames", 3, "evidence", "actual"),
            "scenes[1].frames[3].evidence.actual: expected a string, found a number",
        ),
        (
            _set({"png_sha256": "a"}, "scenes", 1, "frames", 1, "evidence", "actual_hashes"),
            "scenes[1].frames[1].evidence.actual_hashes.color_sha256: missing",
        ),
        (_set(True, "exit_code"), "exit_code: expected a whole number, found true"),
        (_set(5, "provenance"), "provenance: expected an object, found a number"),
        (
            _set({"renderer": 3}, "provenance"),
            "provenance.renderer: expected a string, found a number",
        ),
        (_set({"shard": None}, "work"), "work.out: missing"),
        (
            _set({"a": 1}, "scenes", 1, "exempt"),
            "scenes[1].exempt.a: expected a string, found a number",
        ),
        (
            _set({"a-0": 1}, "scenes", 1, "exempt"),
            "scenes[1].exempt.a-0: expected a string, found a number",
        ),
        (
            _set("x", "scenes", 1, "frames", 1, "metrics"),
            "scenes[1].frames[1].metrics: expected an object, found the string 'x'",
        ),
        (_set(7, "work"), "work: expected an object, found a number"),
        (_set(1.5, "exit_code"), "exit_code: expected a whole number, found a number"),
        (
            _set(None, "scenes", 1, "frames", 1, "evidence"),
            "scenes[1].frames[1].evidence: expected an object, found null",
        ),
    ],
)
def test_a_document_out_of_shape_is_refused_naming_the_place(
    change: Callable[[Any], None], expected: str
) -> None:
    document = golden_document()
    change(document)
    with pytest.raises(ResultsInvalid) as raised:
        validate_results(document, Path("out/results.json"))
    message = "out/results.json: not a results file this harness can read"
    assert str(raised.value) == f"{message} ({expected})"


def test_a_document_of_another_schema_or_not_an_object_is_refused() -> None:
    with pytest.raises(ResultsInvalid, match=r"^r.json: results schema 2 is not supported"):
        validate_results({**golden_document(), "schema": 2}, Path("r.json"))
    with pytest.raises(ResultsInvalid, match=r"^r.json: results schema None is not supported"):
        validate_results({"scenes": []}, Path("r.json"))
    with pytest.raises(ResultsInvalid) as raised:
        validate_results([1, 2], Path("r.json"))
    expected = "r.json: not a results file (expected a JSON object, found an array)"
    assert str(raised.value) == expected


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"{not json", "not a results file (not JSON: Expecting property name"),
        (b'{"schema": 1' + b"1" * 5000 + b"}", "not a results file (not JSON that can be read: "),
        (b'{"schema": 1, "a": "\xff"}', "not a results file (not UTF-8 text at byte 20)"),
        (b"[" * 100_000 + b"]" * 100_000, "not a results file (nested too deep)"),
    ],
)
def test_a_file_that_is_not_json_text_is_refused_naming_it(
    tmp_path: Path, content: bytes, expected: str
) -> None:
    path = tmp_path / "results.json"
    path.write_bytes(content)
    with pytest.raises(ResultsInvalid) as raised:
        read_results_document(path)
    assert str(raised.value).startswith(f"{path}: {expected}")


def test_a_missing_file_or_one_that_is_not_a_regular_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ResultsInvalid) as raised:
        read_results_document(tmp_path / "results.json")
    assert str(raised.value) == f"{tmp_path / 'results.json'}: no such results file"
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)  # reading it would wait for a writer for ever
    with pytest.raises(ResultsInvalid, match="not a regular file"):
        read_results_document(fifo)


def test_a_file_of_the_declared_shape_is_its_document(tmp_path: Path) -> None:
    path = tmp_path / "results.json"
    path.write_text(json.dumps(golden_document()), encoding="utf-8")
    assert read_results_document(path) == golden_document()

"""harness/schemas: valid Draft 2020-12 schemas, shipped, followed by what the harness writes."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator  # type: ignore[import-untyped]

from harness.errors import SceneError
from harness.results.model import SCHEMA_VERSION as RESULTS_SCHEMA
from harness.results.model import Status
from harness.results.reader import validate_results
from harness.scene.names import NAME, check_name
from harness.schemas import schema
from harness.store.manifest import SCHEMA_VERSION as MANIFEST_SCHEMA
from harness.store.manifest import validate_manifest
from tests.conftest import ROOT

MANIFESTS = sorted((ROOT / "golden").glob("*/manifest.json"))
RESULTS = sorted((ROOT / "tests" / "data").glob("*.json"))


def _read(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("name", ["results", "manifest"])
def test_the_schemas_are_valid_draft_2020_12_schemas(name: str) -> None:
    assert schema(name)["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(schema(name))


def test_the_schemas_are_package_data() -> None:
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert "*.json" in pyproject["tool"]["setuptools"]["package-data"]["harness.schemas"]
    shipped = {p.name for p in (ROOT / "harness" / "schemas").glob("*.json")}
    assert shipped == {"results.schema.json", "manifest.schema.json"}


@pytest.mark.parametrize("path", MANIFESTS, ids=lambda p: p.parent.name)
def test_the_committed_manifests_follow_the_schema(path: Path) -> None:
    Draft202012Validator(schema("manifest")).validate(_read(path))
    validate_manifest(_read(path), path.parent.name)


@pytest.mark.parametrize("path", RESULTS, ids=lambda p: p.name)
def test_the_results_documents_follow_the_schema(path: Path) -> None:
    Draft202012Validator(schema("results")).validate(_read(path))
    validate_results(_read(path), path)


def test_there_are_documents_to_validate() -> None:
    assert len(MANIFESTS) >= 6
    assert {p.name for p in RESULTS} >= {"results.json", "results-update.json"}


def test_the_schemas_say_what_the_code_says() -> None:
    """The versions, the statuses and the frame names are the code's, in the schemas too."""
    results, manifest = schema("results"), schema("manifest")
    assert results["properties"]["schema"]["const"] == RESULTS_SCHEMA
    assert manifest["properties"]["schema"]["const"] == MANIFEST_SCHEMA
    assert results["$defs"]["status"]["enum"] == [str(status) for status in Status]
    assert manifest["properties"]["frames"]["propertyNames"]["pattern"] == f"^{NAME}$(?!\\n)"


@pytest.mark.parametrize(
    "name", ["a", "a000", "inside_000", "0-b_c", "a" * 64, "a" * 65, "", "A", "../up", "a\n", "-a"]
)
def test_the_frame_name_pattern_takes_the_names_check_name_takes(name: str) -> None:
    pattern = schema("manifest")["properties"]["frames"]["propertyNames"]["pattern"]
    try:
        check_name("frame", name)
    except SceneError:
        allowed = False
    else:
        allowed = True
    assert bool(re.search(pattern, name)) == allowed

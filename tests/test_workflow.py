"""CI renders on the stack the goldens were made on (issue #24, section 5).

The workflow's every job runs in the Debian 12 container pinned by digest, and
sets up exactly as the README's main-job command does: ``make check`` runs
``scripts/bootstrap.sh`` (libosmesa6 with apt, the pins of ``requirements/``
into ``.venv``) and then ``harness check``.  The set-up line and the command
are read from the Makefile, so the README, the Makefile and the workflow
cannot drift apart.
"""

from __future__ import annotations

import re
from typing import Any

import pytest

from tests.conftest import ROOT

yaml = pytest.importorskip("yaml", reason="PyYAML is not in requirements/dev.txt")

WORKFLOW = ROOT / ".github" / "workflows" / "render-regression.yml"
PINNED_DEBIAN_12 = re.compile(r"debian:12\.\d+@sha256:[0-9a-f]{64}")


def jobs() -> dict[str, dict[str, Any]]:
    document: dict[str, Any] = yaml.safe_load(WORKFLOW.read_text(encoding="utf-8"))
    found: dict[str, dict[str, Any]] = document["jobs"]
    return found


def runs(job: dict[str, Any]) -> list[str]:
    """The shell commands of the job's steps, one string per step."""
    return [step["run"].strip() for step in job["steps"] if "run" in step]


def readme_commands() -> list[str]:
    """The commands of the README's first shell block (the two commands)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"```sh\n(.*?)```", text, re.S)
    assert block is not None, "README.md: no ```sh block"
    return [line.split("#")[0].strip() for line in block[1].splitlines() if line.strip()]


def make_recipe(target: str) -> list[str]:
    """The commands of the Makefile's ``target``, variables expanded, without ``@``."""
    text = (ROOT / "Makefile").read_text(encoding="utf-8")
    variables = dict(re.findall(r"^(\w+) := (.*)$", text, re.M))
    recipe = re.search(rf"^{target}:.*\n((?:\t.*\n)+)", text, re.M)
    assert recipe is not None, f"Makefile: no recipe for {target}"
    commands = []
    for line in recipe[1].splitlines():
        command = line.strip().removeprefix("@")
        while "$(" in command:
            command = re.sub(r"\$\((\w+)\)", lambda m: variables[m[1]], command)
        commands.append(command)
    return commands


def test_every_job_runs_in_the_debian_12_container_pinned_by_digest() -> None:
    images = set()
    for name, job in jobs().items():
        container = job.get("container")
        image = container.get("image") if isinstance(container, dict) else container
        assert isinstance(image, str), f"job {name}: runs on the bare runner, not in a container"
        assert PINNED_DEBIAN_12.fullmatch(image), f"job {name}: {image} is not debian:12.x@sha256"
        images.add(image)
    assert len(images) == 1, f"the jobs run in different containers: {sorted(images)}"


def test_every_job_sets_up_as_the_readmes_make_check_does() -> None:
    assert {"make check", "make test"} <= set(readme_commands())
    setup = [command for command in make_recipe("check") if "scripts/bootstrap.sh" in command]
    assert setup == ["bash scripts/bootstrap.sh runtime"], make_recipe("check")
    for name, job in jobs().items():
        assert setup[0] in runs(job), f"job {name}: does not set up as make check does"
        assert not [run for run in runs(job) if "pip install" in run], f"job {name}: pip install"


def test_the_check_job_runs_make_checks_command_on_its_shard_and_keeps_the_evidence() -> None:
    command = make_recipe("check")[-1]
    assert command == ".venv/bin/harness check"
    job = jobs()["check"]
    checks = [run for run in runs(job) if run.startswith(f"{command} ")]
    assert len(checks) == 1, runs(job)
    for option in ("--shard ${{ matrix.shard }}/2", "--out harness-out", "--junit harness-out/"):
        assert option in checks[0]
    uploads = [step for step in job["steps"] if step.get("uses", "").startswith("actions/upload")]
    assert [step["with"]["path"] for step in uploads] == ["harness-out/"]
    assert uploads[0]["if"] == "always()"

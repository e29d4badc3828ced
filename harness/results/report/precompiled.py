"""The report's templates, compiled ahead of time.

jinja2 compiles a template the first time a process uses it, and for a
passing run's page that is most of the report's cost: about 50–100 ms of
every ``check``.  ``templates/compiled.json`` holds, for each template, the
Python source jinja2 compiles it to and the SHA-256 of the template it was
compiled from.  :class:`PrecompiledLoader` serves a template from there only
while its source still has that hash; an edited template is compiled from
its source as before, so a page is never rendered from stale code.  A test
holds the committed file fresh; after editing a template, regenerate it:

    .venv/bin/python -m harness.results.report.precompiled
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, MutableMapping
from importlib import resources
from pathlib import Path
from typing import Any

import jinja2

COMPILED = "compiled.json"


class PrecompiledLoader(jinja2.BaseLoader):
    """``sources``' templates, from their precompiled Python where it is up to date."""

    def __init__(self, sources: jinja2.BaseLoader, compiled: dict[str, dict[str, str]]) -> None:
        self.sources, self.compiled = sources, compiled

    def get_source(
        self, environment: jinja2.Environment, template: str
    ) -> tuple[str, str | None, Callable[[], bool] | None]:
        return self.sources.get_source(environment, template)

    def list_templates(self) -> list[str]:
        return self.sources.list_templates()

    def load(
        self,
        environment: jinja2.Environment,
        name: str,
        globals: MutableMapping[str, Any] | None = None,
    ) -> jinja2.Template:
        source, filename, uptodate = self.get_source(environment, name)
        entry = self.compiled.get(name)
        if entry is None or entry["sha256"] != source_sha256(source):
            return super().load(environment, name, globals)  # compiled from source
        code = compile(entry["python"], filename or name, "exec")
        return environment.template_class.from_code(environment, code, globals or {}, uptodate)


def source_sha256(source: str) -> str:
    return hashlib.sha256(source.encode("utf-8")).hexdigest()


def read_compiled() -> dict[str, dict[str, str]]:
    """The committed compiled templates; none if the file is absent or unreadable."""
    try:
        text = (resources.files("harness.results.report") / "templates" / COMPILED).read_text(
            "utf-8"
        )
        compiled: dict[str, dict[str, str]] = json.loads(text)
    except (OSError, ValueError):
        return {}
    return compiled


def compile_all(environment: jinja2.Environment) -> dict[str, dict[str, str]]:
    """Every template of ``environment``'s loader, as :data:`COMPILED` holds it."""
    compiled = {}
    for name in environment.list_templates(filter_func=lambda n: n.endswith(".j2")):
        source, filename, _ = environment.loader.get_source(environment, name)  # type: ignore[union-attr]
        python = environment.compile(source, name, filename, raw=True)
        compiled[name] = {"sha256": source_sha256(source), "python": python}
    return compiled


def main() -> None:
    from harness.results.report.page import TEMPLATES, source_environment

    path = Path(str(resources.files("harness.results.report") / TEMPLATES / COMPILED))
    text = json.dumps(compile_all(source_environment()), indent=1, sort_keys=True) + "\n"
    path.write_text(text, encoding="utf-8")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

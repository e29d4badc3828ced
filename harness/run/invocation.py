"""How the harness was invoked, so that every printed hint works when pasted.

In: the program as the person ran it and the ``--scenes``, ``--golden`` and ``--backend``
a command was given; out: an :class:`Invocation`, which the CLI builds once, at its edge,
and hands down, and which writes each hint ("accept with: …") as a whole command line.
"""

from __future__ import annotations

import os
import shlex
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from harness.render.backend import default_backend

DEFAULT_SCENES = Path("scenes")
DEFAULT_GOLDEN = Path("golden")


@dataclass(frozen=True, kw_only=True)
class Invocation:
    """The program and the suite options of the command being run."""

    program: str = "harness"
    scenes: Path = DEFAULT_SCENES
    golden: Path = DEFAULT_GOLDEN
    backend: str = ""  # "" : the default
    out: Path | None = None  # the folder whose results.json ``accept --from`` reads

    def command(self, *words: str, suite: bool = True, backend: bool = True) -> str:
        """``program words… [--scenes S] [--golden G] [--backend B]`` as one shell line.

        ``suite`` adds ``--scenes`` and ``--golden``, ``backend`` adds ``--backend``,
        each only where it differs from the default.
        """
        line = [self.program, *map(shlex.quote, words)]
        if suite and self.scenes != DEFAULT_SCENES:
            line += ["--scenes", shlex.quote(str(self.scenes))]
        if suite and self.golden != DEFAULT_GOLDEN:
            line += ["--golden", shlex.quote(str(self.golden))]
        if backend and self.backend and self.backend != default_backend():
            line += ["--backend", shlex.quote(self.backend)]
        return " ".join(line)

    def accept(self, label: str) -> str:
        """The command that accepts ``label``'s kept render; ``""`` when no folder of
        results was named for ``accept`` to read."""
        if self.out is None:
            return ""
        return self.command("accept", "--from", str(self.out), label, backend=False)


def program_as_invoked(argv0: str | None = None) -> str:
    """The program as a person would type it again: ``harness`` for the console script.

    A script found on ``PATH`` is named by its file name, any other path as given.
    Anything else (``main()`` called from Python) is ``harness``.
    """
    argv0 = sys.argv[0] if argv0 is None else argv0
    name = os.path.basename(argv0)
    if name != "harness":
        return "harness"
    return name if _on_path(name, argv0) else shlex.quote(argv0)


def python_m_harness() -> str:
    """``python -m harness`` with the interpreter that runs now, as it can be typed again."""
    name = os.path.basename(sys.executable)
    python = name if _on_path(name, sys.executable) else shlex.quote(sys.executable)
    return f"{python} -m harness"


def _on_path(name: str, path: str) -> bool:
    """Whether typing ``name`` runs ``path`` itself (not merely the same binary: a
    virtual environment's ``python`` links to the system's, with other packages)."""
    found = shutil.which(name)
    return found is not None and os.path.abspath(found) == os.path.abspath(path)


#: The defaults: ``harness`` with every option left out.
AS_INSTALLED = Invocation()

"""Where a scene script declares its scene: the line of its ``SCENE =`` assignment.

Failures point there (the report, GitHub annotations), so a person lands on
the declaration, not on line 1.  A script that cannot be read or parsed
points at line 1.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path


@functools.cache
def declaration_line(script: str) -> int:
    """The line of the last top-level assignment to ``SCENE`` in ``script``; 1 if none."""
    if not script:
        return 1
    line = 1
    try:
        tree = ast.parse(Path(script).read_text(encoding="utf-8"))
    except (OSError, SyntaxError, UnicodeDecodeError, ValueError):
        return line
    for node in tree.body:
        targets = getattr(node, "targets", None) or [getattr(node, "target", None)]
        if any(isinstance(t, ast.Name) and t.id == "SCENE" for t in targets):
            line = node.lineno
    return line

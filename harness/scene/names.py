"""Scene and frame names: they become folder and file names under ``golden/``."""

from __future__ import annotations

import re

from harness.errors import SceneError

NAME = r"[a-z0-9][a-z0-9_-]{0,63}"  # a scene or frame name, as a regular expression
_NAME = re.compile(NAME)


def check_name(kind: str, name: object) -> str:
    """Return ``name`` if it is a safe path component, else raise :class:`SceneError`.

    Names are 1–64 characters of lower-case letters, digits, ``_`` and ``-``,
    starting with a letter or digit: nothing that could climb out of
    ``golden/`` (``..``, ``/``, ``\\``), hide a file, or differ only in case.
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise SceneError(
            f"{kind} name {name!r} is not allowed: use 1-64 characters of a-z, 0-9, '_' "
            "and '-', starting with a letter or digit"
        )
    return name

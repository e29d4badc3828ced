"""The harness's exceptions: each message names the file, scene or argument at fault.

A name put into a message (a script's path, a scene named after it) goes
through :func:`printable` first, so that whatever characters the file system
allowed in it, the message stays one line and shows the name as it is.
"""

from __future__ import annotations

import re

_UNPRINTABLE = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff]")
_ESCAPES = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def printable(name: object) -> str:
    """``name`` (a path, a file or scene name) with every character that is not printable
    escaped as Python writes it in a string: a newline as ``\\n``, a tab as ``\\t``, an
    escape as ``\\x1b``, a line or paragraph separator as ``\\u2028``, and a byte that was
    not UTF-8 (kept by :func:`os.fsdecode` as a lone surrogate) as ``\\xNN``, the byte.
    Everything else, non-ASCII letters included, is left as it is."""

    def escaped(match: re.Match[str]) -> str:
        char = match.group()
        code = ord(char)
        if char in _ESCAPES:
            return _ESCAPES[char]
        if 0xDC80 <= code <= 0xDCFF:  # surrogateescape: the undecodable byte
            return f"\\x{code - 0xDC00:02x}"
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"

    return _UNPRINTABLE.sub(escaped, str(name))


class HarnessError(Exception):
    """Base class: a problem the harness reports in one line instead of a traceback."""


class SceneError(HarnessError):
    """A scene script cannot be loaded, or declares something invalid."""


class GoldenError(HarnessError):
    """A golden file is missing, unreadable, corrupt or of the wrong size or channels."""


class ImageFileError(HarnessError):
    """An image file cannot be read or written."""


class RendererUnavailable(HarnessError):
    """The OpenGL backend cannot be started."""


class RenderFailed(HarnessError):
    """A render was lost: its process failed or died (:mod:`harness.render.render_process`)."""


class UsageError(HarnessError):
    """The command line asks for something that cannot be done (exit status 2)."""


class UpdateInterrupted(KeyboardInterrupt):
    """Ctrl-C during ``update``: each scene's goldens are wholly old or wholly new."""

    def __init__(self, updated: tuple[str, ...]) -> None:
        super().__init__()
        self.updated = updated

    def state(self) -> str:
        """What the interrupted update left, truthfully, in one line."""
        if not self.updated:
            return "no scene's goldens were changed"
        return (
            f"the goldens of {', '.join(self.updated)} are updated (each scene whole); "
            "every other scene's are unchanged"
        )

"""Every message the harness prints is one line.

:func:`one_line` is applied where a message is printed (the CLI and the pytest plugin),
to text the harness does not control (exception messages of several lines, file names
with newlines, a script's strings with terminal escapes): line breaks become `` | ``,
other control characters ``\\xNN``.  The records in ``results.json`` keep the text.
"""

from __future__ import annotations

import re

_BREAKS = re.compile(r"\s*(?:\r\n|[\n\r\v\f\x85\u2028\u2029])\s*")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def one_line(text: str) -> str:
    """``text`` as a single printable line."""
    joined = _BREAKS.sub(" | ", text.strip()).replace("\t", " ")
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", joined)

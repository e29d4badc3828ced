"""Every message the harness prints is one line.

Messages carry text the harness does not control: exception messages that
span lines (OpenImageIO's, libpng's), file names with newlines in them, a
script's strings with terminal escapes.  :func:`one_line` is applied where a
message is printed (the CLI and the pytest plugin): runs of line breaks
become `` | ``, other control characters are escaped as ``\\xNN`` (so a
name with an escape sequence can neither hide text nor repaint a terminal),
and the text is stripped.  The records in ``results.json`` keep the text as
it was: JSON escapes it already.
"""

from __future__ import annotations

import re

_BREAKS = re.compile(r"\s*(?:\r\n|[\n\r\v\f\x85\u2028\u2029])\s*")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def one_line(text: str) -> str:
    """``text`` as a single printable line."""
    joined = _BREAKS.sub(" | ", text.strip()).replace("\t", " ")
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", joined)

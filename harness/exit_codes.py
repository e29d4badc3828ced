"""The exit status of every ``harness`` command, and ``exit_code`` in ``results.json``.

* ``EXIT_OK`` (0): everything passed (``diff``: PASS or WARNING);
* ``EXIT_FAILED`` (1): a frame or check failed, is missing or errored, a
  script did not load, or the two images of ``diff`` differ;
* ``EXIT_UNUSABLE`` (2): the command could not run (bad arguments, an
  unreadable file, no renderer).
"""

from __future__ import annotations

__all__ = ["EXIT_FAILED", "EXIT_OK", "EXIT_UNUSABLE"]

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_UNUSABLE = 2

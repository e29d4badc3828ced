"""Keep the memory a rendering process frees, so that its next frame need not fault it in.

:func:`keep_freed_memory` fixes glibc malloc's thresholds high in the processes the
harness owns (the ``harness`` command and its workers; never the pytest plugin's, which
is the user's), unless the environment sets them.
"""

from __future__ import annotations

import ctypes
import os

#: Blocks below this size come from the heap (the largest glibc accepts on 64-bit systems).
MMAP_THRESHOLD = 32 * 1024 * 1024
#: Free memory kept at the top of the heap before any is given back.
TRIM_THRESHOLD = 256 * 1024 * 1024
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc's <malloc.h>


def keep_freed_memory() -> bool:
    """Fix this process's malloc thresholds at :data:`MMAP_THRESHOLD` and
    :data:`TRIM_THRESHOLD`; whether it did (only glibc has them, and a setting in the
    environment is left as it is: otherwise nothing changes)."""
    if not _glibc() or _set_by_environment():
        return False
    mallopt = ctypes.CDLL(None).mallopt
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    # Setting either one stops both adapting, so both are set, the mmap threshold first.
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(
        mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD)
    )


def _set_by_environment() -> bool:
    tunables = os.environ.get("GLIBC_TUNABLES", "")
    return "glibc.malloc." in tunables or any(
        name in os.environ for name in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_")
    )


def _glibc() -> bool:
    try:
        return os.confstr("CS_GNU_LIBC_VERSION") is not None
    except (ValueError, OSError, AttributeError):  # not a glibc system, or no confstr
        return False

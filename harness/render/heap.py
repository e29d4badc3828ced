"""Keep the memory a rendering process frees, so that its next frame need not fault it in.

glibc's malloc gives a block above its *mmap threshold* pages of its own,
returned to the kernel when the block is freed, and gives back free memory
at the top of its heap once more than the *trim threshold* of it lies there.
Both thresholds adapt to the largest block freed so far (up to 32 MiB, with
trimming at twice that), which suits a loop that frees each image before it
renders the next, as the bare render loop of ``benchmarks/bare_render.py``
does.  ``check`` holds a frame's images until the checks that need them are
done (four images of colour and depth, 28 MB at 1024²) and then drops them
together: more than the trim threshold, so every frame's memory went back to
the kernel and the next frame's renders faulted it in again, one zeroed
page at a time.  Rendering 200 images at 1024² and dropping them four at a
time took 214,000 minor page faults against 37,000 one at a time, and
1.16–1.44 times as long (five runs); ``tests/test_heap.py`` holds the effect
on such a pattern.

:func:`keep_freed_memory` fixes both thresholds high instead.  The peak
memory is unchanged, but a process no longer shrinks after it: it keeps up
to :data:`TRIM_THRESHOLD` of freed memory, which its next frames reuse (each
``-j`` worker its own).  Only the processes the harness owns call it (the
``harness`` command and its worker processes), not the pytest plugin, which
lives in the user's process; and not where the person running it has set
malloc's thresholds already (``MALLOC_MMAP_THRESHOLD_``,
``MALLOC_TRIM_THRESHOLD_``, or ``glibc.malloc`` tunables in
``GLIBC_TUNABLES``).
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

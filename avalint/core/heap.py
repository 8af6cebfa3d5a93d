"""How the command's heap gives memory back (glibc's malloc; elsewhere nothing changes).

glibc returns a freed block of over 32 MiB to the system at once, and trims the
top of its heap beyond twice its mmap threshold. A check of a large file frees
the file's bytes once they are decoded, then builds its analyses: from memory
the process has never touched, page after page (each first touch a page fault),
where it could reuse the pages it has just let go. ``avalint check`` is one
short process, so its heap may keep what it took, up to ``KEPT``: the next
allocations reuse pages already touched. A worker whose address space is
capped (``--max-memory``) gives memory back again, at glibc's starting thresholds, so
that what an earlier file left in its heap never counts against the next.
"""

from __future__ import annotations

import os

KEPT = 1 << 30
# mallopt's parameters (malloc.h) and the values glibc starts with (set explicitly, they stay fixed:
# glibc no longer raises them as large blocks are freed, so memory goes back sooner, never later).
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_DEFAULT_TRIM, _DEFAULT_MMAP = 128 * 1024, 128 * 1024


def _mallopt():
    """glibc's ``mallopt``, or None under another C library."""
    try:
        if not os.confstr("CS_GNU_LIBC_VERSION"):
            return None
    except (ValueError, OSError):
        return None
    # Imported here for start-up time: only this path needs it.
    import ctypes

    try:
        return ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return None


def keep() -> bool:
    """Large blocks from the heap, and freed memory kept in it (up to ``KEPT``); whether it applied."""
    mallopt = _mallopt()
    return mallopt is not None and bool(mallopt(_M_MMAP_THRESHOLD, KEPT)) and bool(mallopt(_M_TRIM_THRESHOLD, KEPT))


def give_back() -> bool:
    """Freed memory returned to the system at glibc's starting thresholds (128 KiB); whether it applied."""
    mallopt = _mallopt()
    return (
        mallopt is not None
        and bool(mallopt(_M_MMAP_THRESHOLD, _DEFAULT_MMAP))
        and bool(mallopt(_M_TRIM_THRESHOLD, _DEFAULT_TRIM))
    )

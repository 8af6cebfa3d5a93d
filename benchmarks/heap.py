"""The command's kept heap (``avalint.core.heap``) in page faults: what a freed 64 MiB does for the next 32 MiB."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

# Frees 64 MiB it has touched, then touches 32 MiB anew: the faults of the second allocation.
_REUSE = """
import resource, sys
from avalint.core import heap
if sys.argv[1] == "keep":
    assert heap.keep()
elif sys.argv[1] == "give_back":
    assert heap.keep() and heap.give_back()
def faults():
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt
first = bytearray(64 << 20)
first[::4096] = b"x" * len(first[::4096])
del first
before = faults()
second = bytearray(32 << 20)
second[::4096] = b"y" * len(second[::4096])
print(faults() - before)
"""


def faults(mode: str) -> int:
    """Minor page faults of the second allocation in a fresh process, the heap left as ``mode`` says."""
    out = subprocess.run([sys.executable, "-c", _REUSE, mode], capture_output=True, text=True, check=True)
    return int(out.stdout)


def run(row: Callable[..., None]) -> None:
    pages = (32 << 20) // 4096
    default, kept, given = faults("default"), faults("keep"), faults("give_back")
    row(
        "heap: page faults touching 32 MiB after freeing 64 MiB (check's kept heap)",
        f"{kept} faults kept, {given} given back",
        f"glibc default {default} faults",
        f"{kept / max(default, 1):.2f}× default",
        f"kept < {pages // 10}, default and given back > {pages // 2}",
        kept < pages // 10 and default > pages // 2 and given > pages // 2,
    )

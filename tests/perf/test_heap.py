"""The command's heap keeps the pages it freed (glibc), so a large file's analyses reuse what its bytes
held; a worker with a memory cap gives them back. Counted in page faults, never timed."""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys

import pytest

from avalint.core import heap

GLIBC = bool(os.confstr("CS_GNU_LIBC_VERSION")) if hasattr(os, "confstr") else False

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


def _faults(mode: str) -> int:
    out = subprocess.run([sys.executable, "-c", _REUSE, mode], capture_output=True, text=True, check=True)
    return int(out.stdout)


@pytest.mark.skipif(not GLIBC, reason="the heap is tuned under glibc only")
def test_a_kept_heap_serves_new_allocations_from_pages_already_touched():
    pages = (32 << 20) // 4096
    assert _faults("default") > pages // 2  # glibc gave the 64 MiB back: every page is touched anew
    assert _faults("keep") < pages // 10
    assert _faults("give_back") > pages // 2


def test_only_the_check_command_keeps_its_heap(monkeypatch):
    from avalint import cli

    kept = []
    monkeypatch.setattr(heap, "keep", lambda: kept.append(True) or True)
    runs = (
        (["avalint", "rules", "--no-such-option"], []),
        (["avalint", "check", "--no-such-option"], [True]),
        (["avalint", "check", "--watch", "--no-such-option"], []),  # a long-lived process gives memory back
    )
    for argv, expected in runs:
        kept.clear()
        monkeypatch.setattr(sys, "argv", argv)
        with pytest.raises(SystemExit):
            cli.main()
        assert kept == expected


def _capped_worker(marker: str) -> None:
    from avalint.workspace import isolation

    def give_back() -> bool:
        with open(marker, "w") as out:
            out.write("given back")
        return True

    heap.give_back = give_back  # this child's module only
    parent, child = multiprocessing.Pipe()
    parent.send(None)  # no batch: the worker ends at once
    isolation._serve(child, 2048, lambda *arguments: None)


def test_a_worker_with_a_memory_cap_gives_its_heap_back(tmp_path):
    marker = tmp_path / "marker"
    process = multiprocessing.get_context("fork").Process(target=_capped_worker, args=(str(marker),))
    process.start()
    process.join(60)
    assert process.exitcode == 0
    assert marker.read_text() == "given back"

"""Which processes keep their heap (``avalint.core.heap``): the check command does, a capped worker gives
it back. What keeping it saves is measured in page faults by ``python -m benchmarks heap``."""

from __future__ import annotations

import multiprocessing
import sys

import pytest

from avalint.core import heap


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

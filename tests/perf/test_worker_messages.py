"""Workers send their reports a batch at a time when nothing needs each file's start (no timeout)."""

from __future__ import annotations

import os
import signal
from multiprocessing.connection import Connection

import pytest

from avalint.workspace import isolation


class _Named:
    def __init__(self, display: str) -> None:
        self.display = self.path = display


def _name(source: _Named) -> str:
    return source.display


def _dies_on_f07(source: _Named) -> str:
    if source.display == "f07":
        os.kill(os.getpid(), signal.SIGKILL)
    return source.display


def _batches(count: int, size: int) -> list[list]:
    numbered = [(index, (_Named(f"f{index:02d}"),)) for index in range(count)]
    return [numbered[start:start + size] for start in range(0, count, size)]


@pytest.mark.parametrize(("limits", "messages"), [(isolation.Limits(), 4), (isolation.Limits(timeout=60), 12)])
def test_reports_come_back_one_message_a_batch_without_a_timeout(monkeypatch, limits, messages):
    calls: list[int] = []
    real = Connection.recv

    def counting(self: Connection) -> object:  # the supervisor's reads: the workers' are their own copies
        calls.append(1)
        return real(self)

    monkeypatch.setattr(Connection, "recv", counting)
    got: dict = {}
    supervisor = isolation.Supervisor(_name, 2, limits)
    supervisor.run(_batches(12, 3), got.__setitem__)
    assert [got[index] for index in range(12)] == [f"f{index:02d}" for index in range(12)]
    assert len(calls) == messages


def test_a_bulk_batch_whose_worker_dies_is_checked_again_file_by_file():
    got: dict = {}
    supervisor = isolation.Supervisor(_dies_on_f07, 2, isolation.Limits())
    assert supervisor.bulk
    supervisor.run(_batches(12, 3), got.__setitem__)
    assert sorted(got) == list(range(12))
    assert got[7].status == "crashed"
    assert [got[index] for index in range(12) if index != 7] == [f"f{i:02d}" for i in range(12) if i != 7]


def test_a_stream_of_files_goes_out_in_batches_that_double_from_small_to_the_largest():
    """A listing of unknown length starts with small batches (checking begins at once) and doubles
    them, so a long stream costs a message a few hundred files, not one every eight."""
    from avalint.workspace.pipeline import MAX_BATCH, STREAM_BATCH, _batched

    sizes = [len(batch) for batch in _batched(iter(range(5000)), STREAM_BATCH, grow=True)]
    assert sizes[:3] == [STREAM_BATCH, 2 * STREAM_BATCH, 4 * STREAM_BATCH]
    assert max(sizes) == MAX_BATCH and sum(sizes) == 5000
    assert len(sizes) < 5000 // MAX_BATCH + 8
    assert [len(batch) for batch in _batched(range(100), 32)] == [32, 32, 32, 4]  # a known count: fixed size

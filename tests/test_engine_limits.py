"""The engine's bounds: a rule that runs out of memory is the file's ``memory`` status (as while decoding),
and a crowd of findings costs little where it is held."""

from __future__ import annotations

import gc
import pickle
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

import avalint
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.registry import rules
from avalint.format.model import Model
from avalint.repair.fixer import fix_bytes


def _unused(count: int) -> bytes:
    return avalint.dumps(Model(vertices=np.zeros((count, 3), np.float32)))


@pytest.fixture
def hungry_rule(monkeypatch):
    """AVA205's check runs out of memory (as under --max-memory) once it starts."""
    def check(ctx):
        raise MemoryError
        yield  # a generator, as rules are

    monkeypatch.setattr(rules()["AVA205"].module, "check", check)


def test_a_memory_error_inside_a_rule_is_not_an_internal_error(hungry_rule):
    with pytest.raises(MemoryError):
        check_bytes(_unused(3))


def test_a_memory_error_inside_a_rule_is_the_memory_status(hungry_rule, project, invoke):
    Path("m.ava").write_bytes(_unused(3))
    result = invoke("check", "--isolated", "--no-cache", "m.ava")
    assert "not checked (memory)" in result.stderr, result.stderr
    assert "internal error" not in result.stderr and "MemoryError" not in result.stderr


def test_held_findings_are_compact():
    """A crowd's held findings (AVA205 and AVA206 of 20 000 vertices) cost their rows, not a message, a
    pointer and data each: the memory they hold, traced, is under 200 bytes a finding (it was about 600)."""
    data = _unused(20_000)
    check_bytes(data)  # imports and caches first
    gc.collect()
    tracemalloc.start()
    try:
        found = check_bytes(data)
        gc.collect()
        held = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert len(found) == 39_999
    assert held / len(found) < 200
    assert not hasattr(found[0], "__dict__")
    assert len({id(d.fix) for d in found if d.fix is not None}) == 1  # one Fix for every finding of a rule and kind


def test_fixing_a_crowd_holds_rows_not_messages():
    """``fix`` of a file whose 40 000 findings are crowds' rows (nothing it may fix without
    --unsafe-fixes) peaks under 400 bytes a finding, and its remaining findings hold under 200 (about
    840 and 600 when each was a problem of its own)."""
    data = _unused(20_000)
    fix_bytes(data, Settings.default())  # imports and caches first
    gc.collect()
    tracemalloc.start()
    try:
        result = fix_bytes(data, Settings.default())
        gc.collect()
        held, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(result.remaining) == 39_999 and not result.applied
    assert peak / len(result.remaining) < 400
    assert held / len(result.remaining) < 200


def test_the_findings_a_fix_repaired_are_worded_when_read():
    """``fix --unsafe-fixes`` of 20 000 unused vertices: what it says it repaired (pointer and message of
    each) holds the crowd's rows, under 180 bytes a finding with the result's bytes (about 290 when each
    message was made), and reads as the pairs it stands for."""
    data = _unused(20_000)
    fix_bytes(data, Settings.default(), unsafe=True)  # imports and caches first
    gc.collect()
    tracemalloc.start()
    try:
        result = fix_bytes(data, Settings.default(), unsafe=True)
        gc.collect()
        held = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    (applied,) = result.applied
    assert applied.code == "AVA205" and applied.count == len(applied.findings) == 20_000
    assert held / applied.count < 180
    pairs = tuple(applied.findings)
    (said,) = [d.message for d in check_bytes(data) if (d.code, d.pointer) == ("AVA205", "/vertices/3")]
    assert pairs[3] == applied.findings[3] == ("/vertices/3", said)
    assert applied.findings == pairs and applied.findings == list(pairs) and hash(applied.findings) == hash(pairs)
    assert pickle.loads(pickle.dumps(applied)) == applied

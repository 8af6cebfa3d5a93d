"""The engine's bounds: a rule that runs out of memory is the file's ``memory`` status (as while decoding),
and a crowd of findings costs little where it is held."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import avalint
from avalint.analysis.engine import check_bytes
from avalint.analysis.registry import rules
from avalint.format.model import Model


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
    """Each held finding's own objects (the diagnostic, its pointer, message, offset and data) stay small;
    the file name, code, rule name, severity and fix are shared."""
    found = check_bytes(_unused(2000))
    assert len(found) == 3999
    shared = {id(found[0].file), id(found[0].code), id(found[0].rule)}
    own = 0
    for d in found:
        own += sys.getsizeof(d) + sys.getsizeof(d.pointer) + sys.getsizeof(d.offset)
        own += 0 if id(d.data) in shared else sys.getsizeof(d.data)
    fixes = {id(d.fix) for d in found if d.fix is not None}
    assert len(fixes) == 1  # one Fix for every finding of a rule and kind
    assert not hasattr(found[0], "__dict__")
    assert own / len(found) < 500

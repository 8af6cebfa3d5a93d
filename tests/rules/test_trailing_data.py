"""AVA106 trailing-data: nothing may follow the end id (R4)."""

import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.rules import trailing_data

MODEL = samples.grid(2, 2)
MODEL.bones = samples.bones_covering(len(MODEL.vertices), 2)
VALID = dumps(MODEL)


def found(data):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset({"AVA106"})))]


@pytest.mark.parametrize("trailing", [b"\0", b"\n", b"\0\0\0\0\n", VALID])
def test_bytes_after_the_end_id_fire(trailing):
    assert found(VALID + trailing) == [("AVA106", "/trailing", len(VALID), len(trailing))]


def test_a_file_ending_on_its_end_id_does_not_fire():
    assert found(VALID) == []


def test_a_boneless_file_with_bytes_after_its_end_id_fires_too():
    """R13a: a tree that would stop where the header id stands is no tree: the rest is trailing data."""
    boneless = dumps(samples.grid(1, 1))
    assert found(boneless + b"\0\0\0\0") == [("AVA106", "/trailing", len(boneless), 4)]


def test_a_boneless_file_whose_id_a_flag_can_be_reads_as_a_cut_tree():
    data = dumps(samples.grid(1, 1, header_id=b"\1\0\0\0")) + b"\0\0\0\0"
    codes = {d.code for d in check_bytes(data, Settings(frozenset({"AVA103", "AVA106"})))}
    assert codes == {"AVA103"}


def test_the_fix_drops_the_trailing_bytes_and_nothing_else():
    data = VALID + b"junk"
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA106"})))
    assert diagnostic.fix is not None and diagnostic.fix.applicability is Applicability.UNSAFE
    model = loads(data)
    ctx = Context(model)
    fixed = trailing_data.fix(model, [p for p in trailing_data.check(ctx) if p.fixable], ctx)
    assert dumps(fixed) == VALID
    assert loads(dumps(fixed)) == loads(VALID)
    assert dumps(model) == data

"""AVA105 end-id-mismatch: the end id must equal the header id (R3)."""

import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.rules import end_id_mismatch

MODEL = samples.with_textures(samples.cube(header_id=b"\x00\xffA\x07"), {2: samples.gradient(3, 2)})
MODEL.bones = samples.bones_covering(len(MODEL.vertices), 3)
VALID = dumps(MODEL)


def with_end_id(end_id):
    return VALID[:-4] + end_id


def found(data):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset({"AVA105"})))]


@pytest.mark.parametrize("end_id", [b"AVA1", b"\x00\x00\x00\x00", b"\x00\xffA\x06", b"\x07A\xff\x00"])
def test_an_end_id_other_than_the_header_id_fires(end_id):
    assert found(with_end_id(end_id)) == [("AVA105", "/end_id", len(VALID) - 4, 4)]


def test_the_same_id_does_not_fire():
    assert found(VALID) == []
    assert found(dumps(samples.grid(1, 1, header_id=b"\0\0\0\0"))) == []


def test_the_fix_is_safe_and_rewrites_only_the_end_id():
    data = with_end_id(b"ZZZZ")
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA105"})))
    assert diagnostic.fix is not None and diagnostic.fix.applicability is Applicability.SAFE
    model = loads(data)
    ctx = Context(model)
    fixed = end_id_mismatch.fix(model, [p for p in end_id_mismatch.check(ctx) if p.fixable], ctx)
    assert dumps(fixed) == VALID
    assert found(dumps(fixed)) == []
    assert dumps(model) == data  # the input model is left as it was

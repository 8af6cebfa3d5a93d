"""AVA102 unsupported-version: the version field must be 1 (SPEC §1)."""

import struct

import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.rules import unsupported_version

MODEL = samples.grid(2, 1)
VALID = dumps(MODEL)


def with_version(version):
    data = bytearray(VALID)
    struct.pack_into("<i", data, 5, version)
    return bytes(data)


def found(data):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset({"AVA102"})))]


@pytest.mark.parametrize("version", [0, 2, -1, 0x7FFFFFFF, 256])
def test_any_version_but_1_fires(version):
    assert found(with_version(version)) == [("AVA102", "/header/version", 5, 4)]
    (problem,) = unsupported_version.check(Context(loads(with_version(version))))
    assert problem.data["value"] == version


def test_version_1_does_not_fire():
    assert found(VALID) == []
    assert found(with_version(1)) == []


def test_decoding_goes_on_with_the_v1_layout():
    model = loads(with_version(7))
    assert model.version == 7
    assert len(model.vertices) == len(MODEL.vertices) and len(model.patches) == 2


def test_no_fix_is_offered():
    assert unsupported_version.RULE.fix_applicability is None
    (diagnostic,) = check_bytes(with_version(3), Settings(frozenset({"AVA102"})))
    assert diagnostic.fix is None

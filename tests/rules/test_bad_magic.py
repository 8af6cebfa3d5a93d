"""AVA101 bad-magic: the first byte must be 'B' (SPEC §1)."""

import pytest

from avalint import dumps
from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.rules import bad_magic

VALID = dumps(samples.grid(1, 1))


def found(data, codes=("AVA101",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


@pytest.mark.parametrize("magic", [b"A", b"b", b"\x00", b"\xff"])
def test_a_wrong_first_byte_fires(magic):
    assert found(magic + VALID[1:]) == [("AVA101", "/header/magic", 0, 1)]


def test_the_right_magic_does_not_fire():
    assert found(VALID) == []


def test_decoding_goes_on_after_a_bad_magic():
    data = bytearray(b"X" + VALID[1:])
    data[-4:] = b"ZZZZ"  # an end-id mismatch is still found behind the bad magic
    assert found(bytes(data), ("AVA101", "AVA105")) == [
        ("AVA101", "/header/magic", 0, 1),
        ("AVA105", "/end_id", len(VALID) - 4, 4),
    ]


def test_an_empty_file_is_cut_short_not_a_bad_magic():
    assert found(b"", ("AVA101", "AVA103")) == [("AVA103", "/header/magic", 0, None)]


def test_no_fix_is_offered():
    assert bad_magic.RULE.fix_applicability is None and not hasattr(bad_magic, "fix")
    (diagnostic,) = check_bytes(b"C" + VALID[1:], Settings(frozenset({"AVA101"})))
    assert diagnostic.fix is None

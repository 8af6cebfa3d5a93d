"""AVA508 bone-name-encoding."""

import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.wording import quoted_name
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone
from avalint.rules import bone_name_encoding as rule


def found(data):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset({"AVA508"}))))


def named(*names):
    model = samples.grid(1, 1)
    model.bones = [Bone(name=name, parent=None if i == 0 else 0, vertices=[i % 4]) for i, name in enumerate(names)]
    return model


def test_printable_ascii_passes():
    every_printable = bytes(range(0x20, 0x7F))
    assert found(dumps(named(b"root", every_printable, b" ", b"~", b"left arm.001"))) == []


@pytest.mark.parametrize("byte", [0x01, 0x09, 0x0A, 0x1F, 0x7F, 0x80, 0xE4, 0xFF])
def test_a_byte_outside_printable_ascii(byte):
    data = dumps(named(b"root", b"arm" + bytes([byte]) + b"x"))
    assert found(data) == [("AVA508", "/bones/1/name")]
    (problem,) = rule.check(Context(loads(data)))
    assert problem.data == {"bone": 1, "position": 3, "byte": byte, "count": 1}


def test_utf8_names_are_reported_once_per_bone():
    data = dumps(named("händ".encode(), b"ok", "手".encode()))
    assert found(data) == [("AVA508", "/bones/0/name"), ("AVA508", "/bones/2/name")]
    counts = [p.data["count"] for p in rule.check(Context(loads(data)))]
    assert counts == [2, 3]


def test_offset_is_the_name_field():
    data = dumps(named(b"root", b"\xe4rm"))
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA508"})))
    bone = loads(data).layout.bones[1]
    assert (diagnostic.offset, diagnostic.length) == (bone.name_offset, bone.name_length)


@pytest.mark.parametrize(
    "name, shown",
    [
        (b"arm", '"arm"'),
        (b"h\xe4nd", '"h\\xe4nd"'),
        (b"tab\there", '"tab\\x09here"'),
        (b'a"b\\c', '"a\\"b\\\\c"'),
        (b"", '""'),
        (b"x" * 61, '"' + "x" * 60 + '"...'),
    ],
)
def test_quoted_name_escapes_what_is_not_printable(name, shown):
    assert quoted_name(name) == shown

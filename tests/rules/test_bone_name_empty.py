"""AVA506 bone-name-empty."""

import struct

from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model


def found(data, codes=("AVA506",)):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset(codes))))


def named(*names):
    model = samples.grid(1, 1)
    model.bones = [Bone(name=name, parent=None if i == 0 else 0, vertices=[i]) for i, name in enumerate(names)]
    return model


def test_named_bones_pass():
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 3)
    assert found(dumps(model)) == []


def test_an_empty_name():
    data = dumps(named(b"root", b"", b"leg"))
    assert found(data) == [("AVA506", "/bones/1/name")]
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA506"})))
    assert (diagnostic.offset, diagnostic.length) == (loads(data).layout.bones[1].name_offset, 1)


def test_one_byte_names_are_not_empty():
    assert found(dumps(named(b" ", b"x", b"\x01"))) == []


def test_every_empty_name_is_reported_and_not_as_duplicates():
    data = dumps(named(b"", b"arm", b"", b""))
    assert found(data, ("AVA506", "AVA507")) == [
        ("AVA506", "/bones/0/name"), ("AVA506", "/bones/2/name"), ("AVA506", "/bones/3/name"),
    ]


def test_an_empty_name_written_as_bytes():
    # Header, 0 vertices, 0 patches, reserved, one bone with flags 0/0 and an immediate NUL, end id.
    data = (
        b"BAVA1" + struct.pack("<iii", 1, 0, 0) + b"\0" * 4
        + struct.pack("<ii", 0, 0) + b"\0" + struct.pack("<9fi", *[0.0] * 9, 0) + b"AVA1"
    )
    assert loads(data).bones[0].name == b""
    assert found(data) == [("AVA506", "/bones/0/name")]


def test_no_bones():
    assert found(dumps(Model())) == []

"""AVA501 bone-flag-value."""

import struct

import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model
from avalint.rules import bone_flag_value as rule
from tests.rules.rule_helpers import errors


def found(data):
    return [(d.code, d.pointer) for d in check_bytes(data, Settings(frozenset({"AVA501"})))]


def rigged():
    """A grid with a root (progeny 1), two children (sibling 1 on the first) — flags of 0 and 1 only."""
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 3)
    return model


def with_flag(data, bone, flag, value):
    """The file with one stored flag overwritten (progeny at +0, sibling at +4 of the record)."""
    data = bytearray(data)
    offset = loads(bytes(data)).layout.bones[bone].offset + (0 if flag == "progeny" else 4)
    struct.pack_into("<i", data, offset, value)
    return bytes(data)


def test_flags_of_zero_and_one_pass():
    assert found(dumps(rigged())) == []


@pytest.mark.parametrize("value", [2, -1, 0x7FFFFFFF, -0x80000000])
def test_a_progeny_flag_other_than_one(value):
    data = with_flag(dumps(rigged()), 0, "progeny", value)
    assert found(data) == [("AVA501", "/bones/0/progeny")]


def test_a_sibling_flag_other_than_one_with_its_offset():
    data = with_flag(dumps(rigged()), 1, "sibling", 7)
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA501"})))
    assert (diagnostic.code, diagnostic.pointer) == ("AVA501", "/bones/1/sibling")
    assert (diagnostic.offset, diagnostic.length) == (loads(data).layout.bones[1].offset + 4, 4)


def test_both_flags_of_one_bone_deep_in_a_chain():
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 6, chain=True)
    model.bones.append(Bone(name=b"uncle", parent=2))  # bone 3's next sibling, after bone 3's sub-tree
    model.bones[3].stored_flags = (3, -2)
    data = dumps(model)
    assert sorted(found(data)) == [("AVA501", "/bones/3/progeny"), ("AVA501", "/bones/3/sibling")]
    assert [bone.parent for bone in loads(data).bones] == [None, 0, 1, 2, 3, 4, 2]


def test_any_non_zero_flag_is_read_as_one():
    data = with_flag(dumps(rigged()), 0, "progeny", 2)
    assert [bone.parent for bone in loads(data).bones] == [None, 0, 0]


def test_fix_writes_one_and_keeps_the_tree():
    model = Model(
        vertices=samples.grid(1, 1).vertices,
        patches=samples.grid(1, 1).patches,
        bones=[
            Bone(name=b"root", stored_flags=(2, 0), vertices=[0, 1]),
            Bone(name=b"arm", parent=0, stored_flags=(0, 9), vertices=[2]),
            Bone(name=b"leg", parent=0, stored_flags=(5, 0), vertices=[3]),
            Bone(name=b"foot", parent=2, stored_flags=(0, 0)),
        ],
    )
    data = dumps(model)
    assert len(found(data)) == 3
    decoded = loads(data)
    ctx = Context(decoded)
    after = dumps(rule.fix(decoded, list(rule.check(ctx)), ctx))
    assert dumps(decoded) == data
    assert found(after) == []
    assert errors(after) <= errors(data)
    repaired = loads(after)
    assert [b.parent for b in repaired.bones] == [None, 0, 0, 2]
    assert [b.stored_flags for b in repaired.bones] == [(1, 0), (0, 1), (1, 0), (0, 0)]
    assert [b.name for b in repaired.bones] == [b.name for b in decoded.bones]
    # Nothing but the three flag words changed.
    assert len(after) == len(data)
    assert sum(a != b for a, b in zip(after, data, strict=False)) == 3


def test_fix_leaves_bones_it_was_not_asked_about():
    data = with_flag(with_flag(dumps(rigged()), 0, "progeny", 2), 1, "sibling", 3)
    decoded = loads(data)
    ctx = Context(decoded)
    only_first = [p for p in rule.check(ctx) if p.pointer == "/bones/0/progeny"]
    after = dumps(rule.fix(decoded, only_first, ctx))
    assert found(after) == [("AVA501", "/bones/1/sibling")]

"""AVA507 bone-name-duplicate."""

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone
from avalint.rules import bone_name_duplicate as rule


def found(data):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset({"AVA507"}))))


def named(*names):
    model = samples.grid(1, 1)
    model.bones = [Bone(name=name, parent=None if i == 0 else 0, vertices=[i % 4]) for i, name in enumerate(names)]
    return model


def test_distinct_names_pass():
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 30, chain=True)
    assert found(dumps(model)) == []


def test_the_later_bone_is_reported_quoting_the_earlier():
    data = dumps(named(b"root", b"forearm", b"hand", b"forearm"))
    assert found(data) == [("AVA507", "/bones/3/name")]
    (problem,) = rule.check(Context(loads(data)))
    assert problem.data == {"bone": 3, "first": 1}


def test_three_bones_with_one_name_all_quote_the_first():
    data = dumps(named(b"arm", b"x", b"arm", b"arm"))
    assert found(data) == [("AVA507", "/bones/2/name"), ("AVA507", "/bones/3/name")]
    assert [p.data["first"] for p in rule.check(Context(loads(data)))] == [0, 0]


def test_names_are_compared_as_bytes():
    assert found(dumps(named(b"Arm", b"arm", b"arm ", b"\xe4rm", b"\xc3\xa4rm"))) == []
    assert found(dumps(named(b"\xe4rm", b"x", b"\xe4rm"))) == [("AVA507", "/bones/2/name")]


def test_empty_names_are_left_to_ava506():
    assert found(dumps(named(b"", b"a", b""))) == []


def test_duplicates_in_a_deep_chain():
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 20_000, chain=True)
    model.bones[19_999].name = b"bone_17"
    assert found(dumps(model)) == [("AVA507", "/bones/19999/name")]

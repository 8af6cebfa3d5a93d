"""AVA502 bone-vertex-out-of-range."""

import numpy as np
import pytest
from hypothesis import given, settings

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model
from avalint.rules import bone_vertex_out_of_range as rule
from tests.rules.rule_helpers import errors, fix_checked, skinned


def found(data):
    return [(d.code, d.pointer) for d in check_bytes(data, Settings(frozenset({"AVA502"})))]


def rigged(*lists):
    """A 2 x 2 grid (9 vertices) covered by bones_covering, then bones with these vertex lists appended."""
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 3)
    model.bones += [Bone(name=b"extra%d" % i, vertices=v) for i, v in enumerate(lists)]
    return model


def fixed(data):
    model = loads(data)
    ctx = Context(model)
    problems = [p for p in rule.check(ctx) if p.fixable]
    assert problems
    after = dumps(rule.fix(model, problems, ctx))
    assert dumps(model) == data
    return after


def test_covered_grid_passes():
    assert found(dumps(rigged([], [8, 0]))) == []


@pytest.mark.parametrize("index", [9, 913, -1, -(2**31), 2**31 - 1])
def test_an_index_outside_the_vertex_list(index):
    data = dumps(rigged([4, index, 2]))
    assert found(data) == [("AVA502", "/bones/3/vertices/1")]


def test_the_last_vertex_is_in_range():
    assert found(dumps(rigged([8]))) == []


def test_every_bad_index_is_reported_with_its_offset():
    data = dumps(rigged([9, 3, -4], [], [10]))
    diagnostics = check_bytes(data, Settings(frozenset({"AVA502"})))
    assert sorted(d.pointer for d in diagnostics) == [
        "/bones/3/vertices/0", "/bones/3/vertices/2", "/bones/5/vertices/0",
    ]
    layout = loads(data).layout.bones[3]
    first = next(d for d in diagnostics if d.pointer == "/bones/3/vertices/2")
    assert (first.offset, first.length) == (layout.vertices_offset + 8, 4)


def test_a_model_without_vertices():
    model = Model(bones=[Bone(name=b"root", vertices=[0])])
    assert found(dumps(model)) == [("AVA502", "/bones/0/vertices/0")]


def test_fix_drops_only_the_bad_indices():
    data = dumps(rigged([9, 3, -4, 3], [10]))
    after = fixed(data)
    assert found(after) == []
    assert errors(after) <= errors(data)
    before, repaired = loads(data), loads(after)
    assert repaired.bones[3].vertices.tolist() == [3, 3]
    assert repaired.bones[4].vertices.tolist() == []
    assert all(
        np.array_equal(a.vertices, b.vertices) for a, b in zip(before.bones[:3], repaired.bones[:3], strict=False)
    )
    assert [b.parent for b in repaired.bones] == [b.parent for b in before.bones]


@settings(max_examples=80)
@given(skinned(below=3, above=2))
def test_matches_a_direct_reading_and_the_fix_keeps_valid_indices(model):
    count = len(model.vertices)
    expected = {
        f"/bones/{b}/vertices/{k}"
        for b, bone in enumerate(model.bones)
        for k, v in enumerate(bone.vertices.tolist())
        if not 0 <= v < count
    }
    repaired = fix_checked(rule, model, expected)
    for old, new in zip(model.bones, repaired.bones, strict=False):
        assert new.vertices.tolist() == [v for v in old.vertices.tolist() if 0 <= v < count]

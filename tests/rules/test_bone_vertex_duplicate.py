"""AVA503 bone-vertex-duplicate (bone vertex coverage)."""

import numpy as np
from hypothesis import given, settings

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone
from avalint.rules import bone_vertex_duplicate as rule
from tests.rules.rule_helpers import fix_bytes_checked, fix_checked, skinned

COVERAGE = ("AVA502", "AVA503", "AVA504", "AVA505")


def found(data, codes=("AVA503",)):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset(codes))))


def rigged(*lists):
    """A 2 x 2 grid (vertices 0-8), bone 0 listing 0-5, then bones with these vertex lists."""
    model = samples.grid(2, 2)
    model.bones = [Bone(name=b"root", vertices=range(6))]
    model.bones += [Bone(name=b"child%d" % i, parent=0, vertices=v) for i, v in enumerate(lists)]
    return model


def test_covered_grid_passes():
    model = samples.grid(3, 2)
    model.bones = samples.bones_covering(len(model.vertices), 4, chain=True)
    assert found(dumps(model), COVERAGE) == []


def test_a_bone_without_vertices_is_not_a_duplicate():
    data = dumps(rigged([], [6, 7, 8], []))
    assert found(data, COVERAGE) == []


def test_a_vertex_listed_twice():
    data = dumps(rigged([6, 3, 8, 7, 8]))
    assert found(data) == [("AVA503", "/bones/1/vertices/4")]


def test_three_listings_report_the_two_later():
    data = dumps(rigged([7, 7, 6, 7, 8]))
    assert found(data) == [("AVA503", "/bones/1/vertices/1"), ("AVA503", "/bones/1/vertices/3")]


def test_problem_names_the_first_listing():
    model = loads(dumps(rigged([6, 8, 7, 8])))
    (problem,) = rule.check(Context(model))
    assert problem.data == {"bone": 1, "positions": [3], "vertex": 8, "first": 1}


def test_the_same_vertex_in_two_bones_is_not_a_duplicate():
    data = dumps(rigged([6, 7], [7, 8]))
    assert found(data) == []
    assert found(data, COVERAGE) == [("AVA504", "/bones/2/vertices/0")]


def test_an_out_of_range_index_twice_is_ava502s():
    data = dumps(rigged([6, 7, 8, 40, 40]))
    assert found(data, COVERAGE) == [("AVA502", "/bones/1/vertices/3"), ("AVA502", "/bones/1/vertices/4")]


def test_duplicates_are_found_in_every_bone_of_a_deep_chain():
    model = samples.grid(4, 4)
    model.bones = samples.bones_covering(len(model.vertices), 20_000, chain=True)
    owner = {int(v): b for b, bone in enumerate(model.bones) for v in bone.vertices}
    deep, middle = owner[24], owner[12]
    assert deep == 19_999 and 0 < middle < deep
    for b in (deep, middle):
        model.bones[b].vertices = np.repeat(model.bones[b].vertices, 2)
    data = dumps(model)
    assert found(data, COVERAGE) == sorted(
        [("AVA503", f"/bones/{deep}/vertices/1"), ("AVA503", f"/bones/{middle}/vertices/1")]
    )


def test_fix_keeps_the_first_listing_and_every_bone_owns_the_same_vertices():
    data = dumps(rigged([8, 6, 8, 6, 8], [7, 7], []))
    model = loads(data)
    after = fix_bytes_checked(rule, data, COVERAGE)
    repaired = loads(after)
    assert repaired.bones[1].vertices.tolist() == [8, 6]
    assert repaired.bones[2].vertices.tolist() == [7]
    assert [set(b.vertices.tolist()) for b in repaired.bones] == [set(b.vertices.tolist()) for b in model.bones]
    assert [b.parent for b in repaired.bones] == [b.parent for b in model.bones]


@settings(max_examples=80)
@given(skinned(list_size=7))
def test_matches_a_direct_reading_and_the_fix_keeps_content(model):
    count = len(model.vertices)
    expected = set()
    for b, bone in enumerate(model.bones):
        seen = set()
        for k, v in enumerate(bone.vertices.tolist()):
            if 0 <= v < count and v in seen:
                expected.add(f"/bones/{b}/vertices/{k}")
            seen.add(v)
    repaired = fix_checked(rule, model, expected)
    for old, new in zip(model.bones, repaired.bones, strict=False):
        assert set(new.vertices.tolist()) == set(old.vertices.tolist())
        valid = [v for v in new.vertices.tolist() if 0 <= v < count]
        assert len(valid) == len(set(valid))

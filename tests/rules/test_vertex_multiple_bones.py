"""AVA504 vertex-multiple-bones (bone vertex coverage)."""

import numpy as np
from hypothesis import given, settings

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone
from avalint.rules import vertex_multiple_bones as rule
from tests.rules.rule_helpers import fix_bytes_checked, fix_checked, skinned

COVERAGE = ("AVA502", "AVA503", "AVA504", "AVA505")


def found(data, codes=("AVA504",)):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset(codes))))


def rigged(*lists):
    """A 2 x 2 grid (vertices 0-8) with one bone a vertex list, all roots."""
    model = samples.grid(2, 2)
    model.bones = [Bone(name=b"bone%d" % i, vertices=v) for i, v in enumerate(lists)]
    return model


def test_split_coverage_passes():
    model = samples.grid(3, 3)
    model.bones = samples.bones_covering(len(model.vertices), 5)
    assert found(dumps(model), COVERAGE) == []


def test_bones_without_vertices_claim_nothing():
    assert found(dumps(rigged([], range(9), [], []))) == []


def test_a_vertex_in_two_bones_reports_the_later():
    data = dumps(rigged(range(6), [6, 7], [8, 2]))
    assert found(data, COVERAGE) == [("AVA504", "/bones/2/vertices/1")]
    (problem,) = rule.check(Context(loads(data)))
    assert problem.data["first_bone"] == 0 and problem.data["vertex"] == 2


def test_file_order_decides_not_the_tree():
    # Bone 1 is a child of bone 0 and bone 2 a second root: the first listing in file order keeps it.
    model = samples.grid(2, 2)
    model.bones = [
        Bone(name=b"a", vertices=range(4)),
        Bone(name=b"b", parent=0, vertices=[4, 5, 8]),
        Bone(name=b"c", vertices=[6, 7, 8, 4]),
    ]
    assert found(dumps(model)) == [("AVA504", "/bones/2/vertices/2"), ("AVA504", "/bones/2/vertices/3")]


def test_three_claims_report_both_later_bones():
    data = dumps(rigged(range(9), [8], [], [8]))
    assert found(data) == [("AVA504", "/bones/1/vertices/0"), ("AVA504", "/bones/3/vertices/0")]
    assert {p.data["first_bone"] for p in rule.check(Context(loads(data)))} == {0}


def test_a_later_bone_listing_it_twice_is_one_claim():
    data = dumps(rigged(range(8), [3, 8, 3]))
    assert found(data, COVERAGE) == [("AVA503", "/bones/1/vertices/2"), ("AVA504", "/bones/1/vertices/0")]
    (problem,) = rule.check(Context(loads(data)))
    assert problem.data["positions"] == [0, 2]


def test_the_first_bone_listing_it_twice_is_not_a_claim_by_another():
    data = dumps(rigged([0, 1, 0], range(1, 9)))
    assert found(data, COVERAGE) == [("AVA503", "/bones/0/vertices/2"), ("AVA504", "/bones/1/vertices/0")]


def test_out_of_range_indices_are_ava502s():
    data = dumps(rigged([*range(9), 12, -1], [12, -1]))
    assert found(data) == []


def test_a_deep_chain_of_bones():
    model = samples.grid(4, 4)
    model.bones = samples.bones_covering(len(model.vertices), 20_000, chain=True)
    model.bones[-1].vertices = np.append(model.bones[-1].vertices, 0).astype(np.int32)
    assert found(dumps(model), COVERAGE) == [("AVA504", f"/bones/19999/vertices/{len(model.bones[-1].vertices) - 1}")]


def test_fix_keeps_the_first_claim():
    data = dumps(rigged(range(6), [6, 2, 7, 2], [8, 2, 0]))
    after = fix_bytes_checked(rule, data, COVERAGE)
    repaired = loads(after)
    assert [b.vertices.tolist() for b in repaired.bones] == [list(range(6)), [6, 7], [8]]


def owners(model):
    count = len(model.vertices)
    claims: dict[int, list[int]] = {}
    for b, bone in enumerate(model.bones):
        for v in bone.vertices.tolist():
            if 0 <= v < count and b not in claims.setdefault(v, []):
                claims[v].append(b)
    return claims


@settings(max_examples=80)
@given(skinned())
def test_matches_a_direct_reading_and_the_fix_keeps_coverage(model):
    expected = set()
    for v, bones in owners(model).items():
        for b in bones[1:]:
            k = model.bones[b].vertices.tolist().index(v)
            expected.add(f"/bones/{b}/vertices/{k}")
    repaired = fix_checked(rule, model, expected)
    assert {v: b[:1] for v, b in owners(model).items()} == owners(repaired)

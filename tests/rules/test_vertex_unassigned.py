"""AVA505 vertex-unassigned (bone vertex coverage)."""

import numpy as np
import pytest
from hypothesis import given, settings

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context, each_problem
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model
from avalint.rules import vertex_unassigned as rule
from tests.rules.rule_helpers import skinned

COVERAGE = ("AVA502", "AVA503", "AVA504", "AVA505")


def found(data, codes=("AVA505",)):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset(codes))))


def grid_with(*lists, nx=2, ny=2):
    model = samples.grid(nx, ny)
    model.bones = [Bone(name=b"bone%d" % i, vertices=v) for i, v in enumerate(lists)]
    return model


def test_full_coverage_passes():
    model = samples.grid(3, 3)
    model.bones = samples.bones_covering(len(model.vertices), 4, chain=True)
    assert found(dumps(model), COVERAGE) == []


def test_a_model_without_bones_is_not_skinned():
    assert found(dumps(samples.grid(3, 3))) == []
    assert found(dumps(samples.cube())) == []


def test_an_empty_bone_beside_full_coverage_passes():
    assert found(dumps(grid_with([], range(9), [])), COVERAGE) == []


def test_a_used_vertex_no_bone_lists():
    data = dumps(grid_with([0, 1, 2, 3], [4, 5, 6, 8]))
    assert found(data, COVERAGE) == [("AVA505", "/vertices/7")]
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA505"})))
    layout = loads(data).layout
    assert (diagnostic.offset, diagnostic.length) == (layout.vertices_offset + 12 * 7, 12)


def test_the_message_data_names_the_first_patch_using_it():
    (problem,) = each_problem(rule.check(Context(grid_with(range(8)))))
    assert problem.data == {"vertex": 8, "patch": 3}


def test_bones_listing_nothing_are_a_rig_without_skinning():
    assert found(dumps(grid_with([], []))) == [("AVA505", "/bones")]


@pytest.mark.parametrize("extra", [1, 3])
def test_vertices_no_patch_uses_are_not_reported(extra):
    model = grid_with(range(9))
    model.vertices = np.concatenate([model.vertices, np.full((extra, 3), 5.0, np.float32)])
    assert found(dumps(model), COVERAGE) == []


def test_an_unused_vertex_that_a_bone_lists_is_fine_too():
    model = grid_with(range(10))
    model.vertices = np.concatenate([model.vertices, np.full((1, 3), 5.0, np.float32)])
    assert found(dumps(model), COVERAGE) == []


def test_an_out_of_range_index_does_not_cover_a_vertex():
    assert found(dumps(grid_with([*range(8), 9, -1]))) == [("AVA505", "/vertices/8")]


def test_out_of_range_corners_are_ignored():
    model = grid_with(range(9))
    model.patches.corners[2] = [0, 1, 40, -3]
    assert found(dumps(model)) == []
    model.bones[0].vertices = np.arange(8, dtype=np.int32)
    assert found(dumps(model)) == [("AVA505", "/vertices/8")]


def test_a_deep_chain_covering_all_but_one_vertex():
    model = samples.grid(4, 4)
    model.bones = samples.bones_covering(len(model.vertices), 20_000, chain=True)
    owner = next(b for b, bone in enumerate(model.bones) if 12 in bone.vertices.tolist())
    model.bones[owner].vertices = model.bones[owner].vertices[model.bones[owner].vertices != 12]
    assert found(dumps(model), COVERAGE) == [("AVA505", "/vertices/12")]


@settings(max_examples=80)
@given(skinned(bones=4))
def test_matches_a_direct_reading(model):
    count = len(model.vertices)
    used = {v for v in model.patches.corners.ravel().tolist() if 0 <= v < count}
    owned = {v for bone in model.bones for v in bone.vertices.tolist()}
    expected = {f"/vertices/{v}" for v in used - owned} if model.bones else set()
    if expected and not any(len(bone.vertices) for bone in model.bones):
        expected = {"/bones"}  # a rig without skinning: one finding
    assert {p.pointer for p in each_problem(rule.check(Context(model)))} == expected


def test_a_rig_without_skinning_is_one_finding_at_the_bones():
    data = dumps(grid_with([], [], []))
    assert found(data) == [("AVA505", "/bones")]
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA505"})))
    assert "3 bones, none lists a vertex: the rig has no skinning" in diagnostic.message
    assert diagnostic.offset == loads(data).layout.bones[0].offset
    (single,) = check_bytes(dumps(grid_with([])), Settings(frozenset({"AVA505"})))
    assert single.pointer == "/bones" and single.message.startswith("1 bone, it lists no vertex")


def test_a_rig_without_skinning_and_without_patches_is_fine():
    model = Model(vertices=np.zeros((3, 3), np.float32))
    model.bones = [Bone(name=b"root")]
    assert found(dumps(model)) == []


def test_when_some_bone_lists_a_vertex_it_stays_per_vertex():
    assert found(dumps(grid_with([], [0, 1, 2, 3, 4, 5, 6, 7]))) == [("AVA505", "/vertices/8")]
    # A bone listing only indices out of range (AVA502) still lists vertices.
    assert found(dumps(grid_with([], [99]))) == [("AVA505", f"/vertices/{v}") for v in range(9)]

"""avalint.analysis.edit: pure model transformations (inputs untouched, indices renumbered everywhere)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avalint.analysis import edit
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model


def decoded(model):
    """A model as fixes get it: decoded from bytes (layout set, arrays possibly read-only)."""
    return loads(dumps(model))


def test_results_are_marked_not_decoded_and_inputs_untouched():
    model = decoded(samples.with_textures(samples.grid(2, 2), {1: samples.gradient(2, 2)}))
    model.bones = [Bone(name=b"b", vertices=[0, 8])]
    before = dumps(model)
    results = [
        edit.drop_patches(model, np.array([True, False, False, False])),
        edit.remove_vertices(model, np.zeros(9, bool)),
        edit.weld_vertices(model, np.arange(9)),
        edit.snap_edges(model, [0], [1], [1], [3], [False]),
    ]
    for result in results:
        assert result.layout is None and result.decoder_anomalies == []
    assert dumps(model) == before


def test_read_only_arrays_are_not_written():
    model = decoded(samples.grid(2, 1))
    for array in (model.vertices, model.patches.corners, model.patches.controls):
        array.flags.writeable = False
    edit.snap_edges(
        edit.weld_vertices(edit.remove_vertices(model, np.zeros(6, bool)), np.arange(6)), [0], [1], [1], [3], [False]
    )


def test_drop_patches_keeps_order_and_textures():
    red, green = np.full((1, 2, 4), 9, np.uint8), np.full((3, 1, 4), 200, np.uint8)
    model = samples.with_textures(samples.grid(3, 1), {0: red, 2: green})
    after = edit.drop_patches(model, np.array([True, False, False]))
    assert after.patches.corners.tolist() == model.patches.corners[1:].tolist()
    assert np.array_equal(after.patches.attributes, model.patches.attributes[1:])
    assert list(after.patches.textures) == [1] and np.array_equal(after.patches[1].texture.pixels, green)
    assert np.array_equal(after.vertices, model.vertices)


def test_drop_every_patch():
    after = edit.drop_patches(samples.cube(), np.ones(6, bool))
    assert len(after.patches) == 0 and decoded(after).patches == after.patches


def test_remove_vertices_renumbers_corners_and_bones():
    vertices = np.arange(18, dtype=np.float32).reshape(6, 3)
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, [[1, 3, 5, 4]]))
    model.patches.corners[0, 3] = 40  # out of range: stays as it is
    model.bones = [Bone(name=b"a", vertices=[0, 1, 2, 5, -1, 6]), Bone(name=b"b", parent=0, vertices=[2])]
    after = edit.remove_vertices(model, np.array([True, False, True, False, False, False]))
    assert np.array_equal(after.vertices, vertices[[1, 3, 4, 5]])
    assert after.patches.corners.tolist() == [[0, 1, 3, 40]]
    assert after.bones[0].vertices.tolist() == [0, 3, -1, 6]
    assert after.bones[1].vertices.tolist() == [] and after.bones[1].parent == 0
    assert after.bones[0].vertices.dtype == np.int32


def test_removing_a_used_vertex_is_refused():
    with pytest.raises(ValueError, match="corner"):
        edit.remove_vertices(samples.grid(1, 1), np.array([False, False, True, False]))


@settings(max_examples=50)
@given(st.lists(st.booleans(), min_size=16, max_size=16), st.integers(0, 16))
def test_removing_unused_vertices_keeps_every_corner_position(spare, bone_start):
    base = samples.grid(2, 2)
    # Interleave 16 spare vertices with the grid's 9 and renumber the corners to match.
    spare = np.array(spare)
    order = np.argsort(np.concatenate([np.arange(9) * 2.0, np.flatnonzero(spare) * 2.0 + 1]), kind="stable")
    extra = np.full((int(spare.sum()), 3), 99.0, np.float32)
    vertices = np.concatenate([base.vertices, extra])[order]
    new_position = np.empty(len(order), np.int64)
    new_position[order] = np.arange(len(order))
    corners = new_position[base.patches.corners]
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, corners))
    model.bones = [Bone(name=b"b", vertices=np.arange(bone_start, len(vertices)))]
    used = np.zeros(len(vertices), bool)
    used[corners] = True
    after = edit.remove_vertices(model, ~used)
    assert np.array_equal(after.vertices, base.vertices)
    assert np.array_equal(after.vertices[after.patches.corners], model.vertices[model.patches.corners])
    kept = [int(new_position[i]) for i in range(9)]
    assert after.bones[0].vertices.tolist() == [i for i, old in enumerate(kept) if old >= bone_start]


def test_weld_maps_corners_and_bones_but_keeps_the_vertex_list():
    model = samples.grid(1, 1)
    model.bones = [Bone(name=b"b", vertices=[3, 2, 9])]
    after = edit.weld_vertices(model, np.array([0, 1, 2, 1]))
    assert after.patches.corners.tolist() == [[0, 1, 1, 2]]
    assert after.bones[0].vertices.tolist() == [1, 2, 9]
    assert np.array_equal(after.vertices, model.vertices)


def test_weld_targets_must_be_vertices():
    with pytest.raises(ValueError):
        edit.weld_vertices(samples.grid(1, 1), np.array([0, 1, 2, 4]))


def test_resolve_chains_follows_to_the_lowest():
    assert edit.resolve_chains(np.array([0, 0, 1, 2, 4, 4, 5])).tolist() == [0, 0, 0, 0, 4, 4, 4]
    assert edit.resolve_chains(np.zeros(0, np.int64)).tolist() == []


@pytest.mark.parametrize("same", [False, True])
def test_snap_edges_gives_both_the_same_points(same):
    model = samples.grid(2, 1)
    controls = model.patches.controls
    controls[0, L.CONTROL_INDEX["p8"]] = (1, 0, 0)
    controls[0, L.CONTROL_INDEX["p12"]] = (2, 0, 0)
    controls[1, L.CONTROL_INDEX["p9"]] = (3, 0, 0)
    controls[1, L.CONTROL_INDEX["p5"]] = (4, 0, 0)
    after = edit.snap_edges(model, [0], [1], [1], [3], [same]).patches.controls
    p8, p12 = after[0, L.CONTROL_INDEX["p8"], 0], after[0, L.CONTROL_INDEX["p12"], 0]
    p9, p5 = after[1, L.CONTROL_INDEX["p9"], 0], after[1, L.CONTROL_INDEX["p5"], 0]
    if same:  # patch 1 walks p9, p5 the same way patch 0 walks p8, p12
        assert (p8, p12, p9, p5) == (2.0, 3.0, 2.0, 3.0)
    else:  # reverse order: p8 <-> p5, p12 <-> p9
        assert (p8, p12, p9, p5) == (2.5, 2.5, 2.5, 2.5)
    assert model.patches.controls[0, L.CONTROL_INDEX["p8"], 0] == 1.0


def test_snap_of_nothing_changes_nothing():
    model = samples.grid(2, 2)
    assert edit.snap_edges(model, [], [], [], [], []) == model

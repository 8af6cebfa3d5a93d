"""AVA205 unused-vertex, and its renumbering fix."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model, Patches
from avalint.rules import unused_vertex as rule
from tests.rules.rule_helpers import fixed_by


def found(model):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset({"AVA205"})))]


def with_extra_vertex(model, at, position=(7.0, 7.0, 7.0)):
    """``model`` with one more vertex inserted at index ``at`` (corners renumbered to match)."""
    vertices = np.insert(model.vertices, at, position, axis=0)
    corners = model.patches.corners.copy()
    corners[corners >= at] += 1
    patches = Patches(corners, model.patches.controls, model.patches.attributes, model.patches.textures)
    return Model(vertices=vertices, patches=patches, bones=list(model.bones))


def test_clean_grid_and_cube_have_no_finding():
    assert found(samples.grid(3, 3)) == [] and found(samples.cube()) == []


@pytest.mark.parametrize("at", [0, 5, 16])
def test_a_vertex_no_corner_uses_fires(at):
    assert found(with_extra_vertex(samples.grid(3, 3), at)) == [("AVA205", f"/vertices/{at}")]


def test_a_bone_reference_is_not_a_use():
    model = with_extra_vertex(samples.grid(1, 1), 4)
    model.bones = [Bone(name=b"b", vertices=[4])]
    assert found(model) == [("AVA205", "/vertices/4")]


def test_a_corner_of_a_patch_with_another_bad_corner_still_uses_its_vertex():
    model = samples.grid(1, 1)
    model.patches.corners[0, 0] = 50  # AVA201; vertex 0 is no longer used, vertices 1, 2, 3 are
    assert found(model) == [("AVA205", "/vertices/0")]


def test_a_file_without_patches_uses_no_vertex():
    model = Model(vertices=samples.CUBE_VERTICES)
    assert found(model) == [("AVA205", f"/vertices/{i}") for i in range(8)]


def test_fix_renumbers_every_corner_and_bone_index():
    base = samples.grid(3, 3)
    model = with_extra_vertex(with_extra_vertex(base, 0), 7)
    # Bone indices after both insertions: 0 and 7 are the unused vertices, 999 and -3 are out of range.
    model.bones = [
        Bone(name=b"root", vertices=[0, 1, 8, 999]),
        Bone(name=b"arm", parent=0, vertices=[7, -3, 17]),
    ]
    after = fixed_by(rule, model)
    assert np.array_equal(after.vertices, base.vertices)
    assert np.array_equal(after.patches.corners, base.patches.corners)
    assert np.array_equal(after.patches.controls, base.patches.controls)
    assert after.bones[0].vertices.tolist() == [0, 6, 999]
    assert after.bones[1].vertices.tolist() == [-3, 15]
    assert after.bones[1].parent == 0
    assert found(after) == []


def test_fix_keeps_every_corner_position():
    model = with_extra_vertex(with_extra_vertex(samples.cube(), 3, (5, 5, 5)), 0, (6, 6, 6))
    after = fixed_by(rule, model)
    assert np.array_equal(after.vertices[after.patches.corners], model.vertices[model.patches.corners])

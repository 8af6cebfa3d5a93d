"""AVA213 inconsistent-orientation: neighbours walk a shared edge in opposite directions (R9)."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import inconsistent_orientation as rule


def found(model):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset({"AVA213"})))]


def flipped(model, *patches):
    corners = model.patches.corners.copy()
    corners[list(patches)] = corners[list(patches)][:, ::-1]
    return Model(vertices=model.vertices, patches=samples.patches_for(model.vertices, corners))


def test_clean_grid_and_cube_have_no_finding():
    assert found(samples.grid(4, 3)) == [] and found(samples.cube()) == []


def test_a_rotated_cycle_keeps_its_orientation():
    model = samples.cube()
    corners = model.patches.corners.copy()
    corners[2] = np.roll(corners[2], 1)
    assert found(Model(vertices=model.vertices, patches=samples.patches_for(model.vertices, corners))) == []


def test_a_flipped_patch_in_a_strip_fires_once():
    assert found(flipped(samples.grid(2, 1), 1)) == [("AVA213", "/patches/1")]


def test_a_flipped_cube_face_fires_on_each_of_its_four_edges():
    assert found(flipped(samples.cube(), 5)) == [("AVA213", "/patches/5")] * 4


@pytest.mark.parametrize("face", range(6))
def test_flipping_every_face_is_consistent_again(face):
    every = flipped(samples.cube(), *range(6))
    assert found(every) == []
    assert len(found(flipped(every, face))) == 4


def test_the_middle_of_a_grid_flipped_fires_on_its_four_edges():
    model = flipped(samples.grid(3, 3), 4)
    assert sorted(found(model)) == [("AVA213", "/patches/4")] * 2 + [("AVA213", "/patches/5"), ("AVA213", "/patches/7")]


def test_no_fix_is_offered():
    assert rule.RULE.fix_applicability is None and not hasattr(rule, "fix")

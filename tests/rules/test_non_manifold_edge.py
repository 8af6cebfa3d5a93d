"""AVA212 non-manifold-edge: an edge bounds at most two patches (R9)."""

import numpy as np

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import non_manifold_edge as rule

# Three quads around vertex 0, each sharing one edge with the next: a manifold fan.
ANGLES = np.radians(np.arange(0, 360, 60))
FAN_VERTICES = np.vstack([[[0, 0, 0]], np.stack([np.cos(ANGLES), np.sin(ANGLES), np.zeros(6)], axis=1)])
FAN_VERTICES = np.vstack([FAN_VERTICES, [[1, 0, 1], [0, 0, 1], [1, 0, -1]]]).astype(np.float32)
FAN = [[0, 1, 2, 3], [0, 3, 4, 5], [0, 5, 6, 1]]
FIN = [1, 0, 8, 7]  # a fourth patch standing on edge 0 - 1


def found(corners, codes=("AVA212",)):
    model = Model(vertices=FAN_VERTICES, patches=samples.patches_for(FAN_VERTICES, corners))
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset(codes)))]


def test_a_three_patch_fan_is_manifold():
    assert found(FAN, ("AVA212", "AVA213", "AVA211")) == []


def test_clean_grid_and_cube_have_no_finding():
    for model in (samples.grid(3, 3), samples.cube()):
        assert [d.code for d in check_bytes(dumps(model), Settings(frozenset({"AVA212"})))] == []


def test_a_third_patch_on_an_edge_fires_once_at_that_patch():
    assert found(FAN + [FIN]) == [("AVA212", "/patches/3")]


def test_an_edge_of_four_patches_fires_once():
    assert found(FAN + [FIN, [0, 1, 9, 8]]) == [("AVA212", "/patches/3")]


def test_the_finding_names_every_patch():
    model = Model(vertices=FAN_VERTICES, patches=samples.patches_for(FAN_VERTICES, FAN + [FIN, [0, 1, 9, 8]]))
    (problem,) = rule.check(Context(model))
    assert problem.data["patches"] == [0, 2, 3, 4]


def test_each_non_manifold_edge_is_reported():
    # The fin's twin on edge 0 - 3 makes a second one.
    assert found(FAN + [FIN, [3, 0, 8, 9]]) == [("AVA212", "/patches/3"), ("AVA212", "/patches/4")]


def test_no_fix_is_offered():
    assert rule.RULE.fix_applicability is None and not hasattr(rule, "fix")

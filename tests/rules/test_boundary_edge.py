"""AVA214 boundary-edge: edges used by one patch only; off by default."""

from collections import Counter

import numpy as np

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import boundary_edge as rule


def found(model, codes=("AVA214",)):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset(codes)))]


def test_it_is_off_by_default_and_info():
    assert rule.RULE.default_enabled is False
    assert "AVA214" not in Settings.default().selected
    assert [d.code for d in check_bytes(dumps(samples.grid(2, 2))) if d.code == "AVA214"] == []
    assert rule.RULE.severity.value == "info"


def test_a_cube_has_no_boundary_edge():
    assert found(samples.cube()) == []


def test_a_grid_border_is_boundary_and_its_inside_is_not():
    model = samples.grid(3, 2)
    problems = list(rule.check(Context(model)))
    assert len(problems) == 2 * (3 + 2)
    # Corner patches have two open edges, other border patches one, and the grid has no inner patch.
    assert Counter(p.pointer for p in problems) == {
        "/patches/0": 2, "/patches/1": 1, "/patches/2": 2, "/patches/3": 2, "/patches/4": 1, "/patches/5": 2,
    }
    inner = {(p.data["patch"], p.data["side"]) for p in problems}
    assert (1, 2) not in inner and (4, 0) not in inner  # the edge patches 1 and 4 share


def test_the_border_is_only_ava214():
    assert found(samples.grid(3, 3), ("AVA211", "AVA212", "AVA213")) == []


def test_an_open_cube_has_the_four_edges_of_its_hole():
    model = samples.cube()
    keep = np.arange(1, 6)
    open_box = Model(vertices=model.vertices, patches=model.patches.take(keep))
    assert found(open_box) == [("AVA214", f"/patches/{p}") for p in (1, 2, 3, 4)]


def test_patches_with_bad_corners_are_not_in_edge_analysis():
    model = samples.grid(2, 1)
    model.patches.corners[1, 2] = 77
    assert found(model) == [("AVA214", "/patches/0")] * 4

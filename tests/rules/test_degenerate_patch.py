"""AVA203 degenerate-patch, and what a degenerate patch does to edge analysis (R9)."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import degenerate_patch as rule

EDGE_RULES = ("AVA211", "AVA212", "AVA213", "AVA214")


def found(model, codes=("AVA203",)):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset(codes)))]


def with_patch(model, corners):
    vertices = model.vertices
    corners = np.vstack([model.patches.corners, np.asarray(corners, np.int32).reshape(-1, 4)])
    return Model(vertices=vertices, patches=samples.patches_for(vertices, corners))


def test_clean_grid_and_cube_have_no_finding():
    assert found(samples.grid(3, 3)) == [] and found(samples.cube()) == []


@pytest.mark.parametrize(
    "corners", [[3, 4, 4, 9], [3, 4, 9, 3], [3, 3, 3, 3], [4, 9, 4, 9], [4, 4, 9, 9], [9, 3, 9, 5]]
)
def test_repeated_corner_fires(corners):
    assert found(with_patch(samples.grid(3, 3), corners)) == [("AVA203", "/patches/9")]


def test_four_distinct_corners_do_not_fire_even_at_one_position():
    model = samples.grid(1, 1)
    model.vertices[:] = 0.0  # distinct indices, coincident positions: AVA206's business
    assert found(model) == []


def test_a_quad_collapsed_to_a_triangle_shares_its_edges_normally():
    # grid(1, 1) is patch [0, 1, 3, 2]; a triangle [1, 4, 4, 3] closes on its edge 1 -> 3.
    base = samples.grid(1, 1)
    vertices = np.vstack([base.vertices, [[2.0, 0.5, 0.0]]]).astype(np.float32)
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 3, 2], [1, 4, 4, 3]]))
    assert found(model) == [("AVA203", "/patches/1")]
    assert found(model, ("AVA211", "AVA212", "AVA213")) == []
    # The collapsed edge 4 -> 4 is no edge, and 1 -> 3 is shared: only the five outer edges are open.
    assert sorted(found(model, ("AVA214",))) == [("AVA214", "/patches/0")] * 3 + [("AVA214", "/patches/1")] * 2


@pytest.mark.parametrize("corners", [[0, 1, 0, 1], [0, 1, 0, 4], [1, 1, 0, 0], [4, 4, 4, 4]])
def test_a_folded_patch_creates_no_edge_findings(corners):
    model = with_patch(samples.grid(2, 1), corners)
    assert found(model) == [("AVA203", "/patches/2")]
    assert found(model, EDGE_RULES) == found(samples.grid(2, 1), EDGE_RULES)


def test_no_fix_is_offered():
    assert rule.RULE.fix_applicability is None and not hasattr(rule, "fix")

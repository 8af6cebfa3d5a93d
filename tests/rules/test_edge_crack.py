"""AVA211 edge-crack: shared edges must have identical interior control points (R9)."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Options
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import edge_crack as rule
from tests.rules.rule_helpers import fixed_by

# grid(2, 1): patch 0 is [0, 1, 4, 3], patch 1 is [1, 2, 5, 4]. Patch 0's edge 1 (1 -> 4, interior p8, p12)
# is patch 1's edge 3 (4 -> 1, interior p9, p5): opposite directions, so p8 <-> p5 and p12 <-> p9.
DIAGONAL = float(np.sqrt(5.0))
OPPOSITE = {"p8": "p5", "p12": "p9"}


def found(model, options=None, codes=("AVA211",)):
    selected = Settings(frozenset(codes), options=options or Options())
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), selected)]


def moved(model, patch, name, delta):
    model.patches.controls[patch, L.CONTROL_INDEX[name]] += np.asarray(delta, np.float32)
    return model


def test_clean_grid_and_cube_have_no_finding():
    assert found(samples.grid(4, 3)) == [] and found(samples.cube()) == []


@pytest.mark.parametrize("name", ["p8", "p12"])
def test_a_moved_interior_point_fires_at_the_later_patch(name):
    model = moved(samples.grid(2, 1), 0, name, (0, 0, 1e-3))
    assert found(model) == [("AVA211", f"/patches/1/controls/{OPPOSITE[name]}")]


def test_within_tolerance_does_not_fire_and_beyond_does():
    assert found(moved(samples.grid(2, 1), 1, "p5", (0, 0, 0.5e-6 * DIAGONAL))) == []
    assert found(moved(samples.grid(2, 1), 1, "p5", (0, 0, 3e-6 * DIAGONAL))) == [("AVA211", "/patches/1/controls/p5")]


def test_the_tolerance_is_an_option():
    model = moved(samples.grid(2, 1), 1, "p9", (0, 1e-3, 0))
    assert found(model, Options(edge_tolerance=1e-3)) == []
    assert found(model, Options(edge_tolerance=1e-4)) == [("AVA211", "/patches/1/controls/p9")]


def test_points_off_the_shared_edge_are_not_compared():
    model = moved(moved(samples.grid(2, 1), 0, "p6", (0, 0, 1)), 1, "p2", (0, 0, 1))
    assert found(model) == []


def test_a_same_direction_pair_matches_in_the_same_order():
    # Patch 1 walked backwards: [4, 5, 2, 1], edges 4 -> 5, 5 -> 2, 2 -> 1, 1 -> 4.
    vertices = samples.grid(2, 1).vertices
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 4, 3], [4, 5, 2, 1]]))
    assert found(model, codes=("AVA211", "AVA213")) == [("AVA213", "/patches/1")]
    # Patch 0 walks 1 -> 4 with p8, p12; patch 1 walks 1 -> 4 as edge 3 with p9, p5: p8 <-> p9.
    assert found(moved(model, 0, "p8", (0, 0, 1e-2))) == [("AVA211", "/patches/1/controls/p9")]


def test_a_zero_diagonal_needs_exact_equality():
    vertices = np.zeros((6, 3), np.float32)
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, samples.grid(2, 1).patches.corners))
    assert found(model) == []
    assert found(moved(model, 1, "p5", (0, 0, 1e-30))) == [("AVA211", "/patches/1/controls/p5")]


def test_non_finite_interior_points_are_left_to_ava202():
    model = moved(samples.grid(2, 1), 0, "p8", (np.nan, 0, 0))
    assert found(model) == []


def test_edges_of_more_than_two_patches_are_left_to_ava212():
    vertices = np.vstack([samples.grid(2, 1).vertices, [[1, 0.5, 1], [1, 0.5, 2]]]).astype(np.float32)
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 4, 3], [1, 2, 5, 4], [1, 4, 7, 6]]))
    model = moved(model, 0, "p8", (0, 0, 1))
    assert found(model, codes=("AVA211", "AVA212")) == [("AVA212", "/patches/2")]


def test_every_cracked_edge_is_reported():
    model = samples.grid(3, 3)
    model.patches.controls[:, :, 2] += np.linspace(0, 1, 9, dtype=np.float32)[:, None]
    assert len(found(model)) == 12  # every interior edge of a 3 x 3 grid


def test_fix_snaps_both_edges_to_their_mean():
    model = moved(moved(samples.grid(2, 1), 0, "p8", (0, 0, 0.25)), 0, "p12", (0, 0, -0.5))
    before = model.patches.controls.copy()
    after = fixed_by(rule, model)
    controls = after.patches.controls
    index = L.CONTROL_INDEX
    for mine, theirs in OPPOSITE.items():
        mean = (before[0, index[mine]].astype(np.float64) + before[1, index[theirs]]) / 2
        assert np.array_equal(controls[0, index[mine]], mean.astype(np.float32))
        assert np.array_equal(controls[1, index[theirs]], controls[0, index[mine]])
    others = [i for i in range(12) if L.CONTROL_NAMES[i] not in ("p8", "p12", "p5", "p9")]
    assert np.array_equal(controls[:, others], before[:, others])
    assert found(after) == []


def test_fix_of_many_cracks_on_one_patch():
    model = samples.grid(3, 3)
    model.patches.controls[4, :, 2] += 0.1  # the middle patch lifted: four cracks
    assert len(found(model)) == 4
    assert found(fixed_by(rule, model)) == []


def test_a_crack_whose_float32_difference_overflows_is_found_and_snapped():
    # Issue 8, item 17: 3e38 - (-3e38) is inf in float32; the distance is taken in float64.
    model = samples.grid(2, 1)
    model.patches.controls[0, L.CONTROL_INDEX["p8"]] = (1, 1 / 3, 3e38)
    model.patches.controls[1, L.CONTROL_INDEX["p5"]] = (1, 1 / 3, -3e38)
    assert found(model) == [("AVA211", "/patches/1/controls/p5")]
    snapped = fixed_by(rule, model)
    assert found(snapped) == []
    controls = snapped.patches.controls
    assert controls[0, L.CONTROL_INDEX["p8"], 2] == controls[1, L.CONTROL_INDEX["p5"], 2] == 0

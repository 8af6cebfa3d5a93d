"""AVA204 duplicate-patch: the same corner cycle in any rotation or direction."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import duplicate_patch as rule
from tests.rules.rule_helpers import fixed_by

CYCLE = [4, 5, 9, 8]  # patch 4 of grid(3, 3)
ROTATIONS = [CYCLE[r:] + CYCLE[:r] for r in range(4)]
VARIANTS = ROTATIONS + [list(reversed(c)) for c in ROTATIONS]


def found(model):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset({"AVA204"})))]


def with_patches(model, *extra):
    corners = np.vstack([model.patches.corners, np.asarray(extra, np.int32).reshape(-1, 4)])
    return Model(vertices=model.vertices, patches=samples.patches_for(model.vertices, corners))


def test_clean_grid_and_cube_have_no_finding():
    assert found(samples.grid(3, 3)) == [] and found(samples.cube()) == []


@pytest.mark.parametrize("cycle", VARIANTS)
def test_every_rotation_and_direction_is_the_same_cycle(cycle):
    assert found(with_patches(samples.grid(3, 3), cycle)) == [("AVA204", "/patches/9")]


@pytest.mark.parametrize("corners", [[4, 9, 5, 8], [4, 5, 9, 10], [5, 4, 9, 8], [4, 4, 9, 8]])
def test_same_vertices_in_another_cycle_or_one_changed_corner_do_not_fire(corners):
    assert found(with_patches(samples.grid(3, 3), corners)) == []


def test_the_earlier_patch_is_kept_and_each_later_copy_reported():
    model = with_patches(samples.grid(3, 3), VARIANTS[3], [0, 5, 10, 15], VARIANTS[6])
    assert found(model) == [("AVA204", "/patches/9"), ("AVA204", "/patches/11")]


def test_degenerate_cycles_compare_too():
    model = with_patches(samples.grid(3, 3), [1, 2, 2, 6], [2, 2, 1, 6], [2, 6, 1, 2], [2, 1, 2, 6])
    assert found(model) == [("AVA204", "/patches/10"), ("AVA204", "/patches/11")]


def test_patches_with_out_of_range_corners_are_left_to_ava201():
    model = with_patches(samples.grid(3, 3), [4, 5, 9, 8], [8, 5, 4, 9])
    model.patches.corners[9:] = [[4, 5, 99, 8], [99, 5, 4, 8]]
    assert found(model) == []


def test_canonical_cycles_agree_for_all_variants():
    cycles = rule.canonical_cycles(np.array(VARIANTS, np.int64))
    assert (cycles == cycles[0]).all() and cycles[0].tolist() == [4, 5, 9, 8]


def test_fix_drops_the_later_copies_and_keeps_textures_attached():
    texture = samples.gradient(3, 2)
    model = samples.with_textures(with_patches(samples.grid(3, 3), VARIANTS[5], [0, 5, 10, 15]), {10: texture})
    after = fixed_by(rule, model)
    assert len(after.patches) == 10
    assert after.patches.corners[:9].tolist() == samples.grid(3, 3).patches.corners.tolist()
    assert after.patches.corners[9].tolist() == [0, 5, 10, 15]
    assert list(after.patches.textures) == [9] and np.array_equal(after.patches[9].texture.pixels, texture)
    assert found(after) == []


def _brute_force(corners, vertex_count):
    """Later patches whose cycle, in some rotation or direction, an earlier valid patch has."""
    seen, later = {}, []
    for index, cycle in enumerate(corners.tolist()):
        if not all(0 <= c < vertex_count for c in cycle):
            continue
        readings = [cycle[r:] + cycle[:r] for r in range(4)]
        readings += [list(reversed(reading)) for reading in readings]
        key = min(tuple(reading) for reading in readings)
        if key in seen:
            later.append(f"/patches/{index}")
        else:
            seen[key] = index
    return later


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402


@settings(max_examples=100)
@given(arrays(np.int32, st.tuples(st.integers(1, 40), st.just(4)), elements=st.integers(-1, 6)))
def test_the_hashed_search_agrees_with_comparing_every_cycle(corners):
    # Six vertices and many patches: shared corner sets and hash ties are everywhere.
    vertices = np.arange(18, dtype=np.float32).reshape(6, 3)
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, np.clip(corners, 0, 5)))
    model.patches.corners = corners
    ctx = Context(model)
    assert sorted(p.pointer for p in rule.check(ctx)) == sorted(_brute_force(corners, 6))

"""AVA206 coincident-vertices: within a tolerance relative to the bounding-box diagonal."""


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.facts import Facts
from avalint.analysis.rule import Context, Options, each_problem
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model
from avalint.rules import coincident_vertices as rule
from tests.rules.rule_helpers import fixed_by

GRID_DIAGONAL = float(np.sqrt(8.0))  # grid(2, 2) spans (0, 0, 0) .. (2, 2, 0)


def found(model, options=None, codes=("AVA206",)):
    selected = Settings(frozenset(codes), options=options or Options())
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), selected)]


def with_vertices(model, *positions):
    vertices = np.vstack([model.vertices, np.asarray(positions, np.float32).reshape(-1, 3)])
    return Model(vertices=vertices, patches=model.patches, bones=list(model.bones))


def test_clean_grid_and_cube_have_no_finding():
    assert found(samples.grid(3, 3)) == [] and found(samples.cube()) == []


def test_an_exact_copy_of_a_vertex_fires():
    assert found(with_vertices(samples.grid(2, 2), (1.0, 1.0, 0.0))) == [("AVA206", "/vertices/9")]


@pytest.mark.parametrize("axis", range(3))
def test_within_tolerance_fires_and_beyond_does_not(axis):
    offset = np.zeros(3)
    offset[axis] = 0.5e-6 * GRID_DIAGONAL
    assert found(with_vertices(samples.grid(2, 2), (1.0, 1.0, 0.0) + offset)) == [("AVA206", "/vertices/9")]
    offset[axis] = 2e-6 * GRID_DIAGONAL
    assert found(with_vertices(samples.grid(2, 2), (1.0, 1.0, 0.0) + offset)) == []


def test_the_tolerance_is_an_option():
    model = with_vertices(samples.grid(2, 2), (1.001, 1.0, 0.0))
    assert found(model) == []
    assert found(model, Options(coincident_tolerance=1e-3)) == [("AVA206", "/vertices/9")]
    # Large enough, every grid neighbour coincides with vertex 0's chain.
    assert len(found(samples.grid(2, 2), Options(coincident_tolerance=0.5))) == 8


def test_each_later_vertex_names_the_lowest_one():
    model = with_vertices(samples.grid(2, 2), (2, 2, 0), (2, 2, 0))
    assert found(model) == [("AVA206", "/vertices/9"), ("AVA206", "/vertices/10")]
    ctx = Context(loads(dumps(model)))
    assert [p.data["into"] for p in each_problem(rule.check(ctx))] == [8, 8]


def test_nan_never_coincides():
    model = with_vertices(samples.grid(1, 1), (np.nan, 0, 0), (np.nan, 0, 0), (np.inf, 0, 0), (np.inf, 0, 0))
    assert found(model) == []


def test_a_zero_diagonal_makes_only_exact_positions_coincide():
    model = Model(vertices=np.array([[1, 1, 1], [1, 1, 1], [np.nan, 1, 1]], np.float32))
    assert Facts(model, Options()).diagonal == 0.0
    assert found(model) == [("AVA206", "/vertices/1")]


def test_negative_zero_is_zero():
    model = Model(vertices=np.array([[0, 0, 0], [5, 5, 5], [-0.0, 0, -0.0]], np.float32))
    assert found(model) == [("AVA206", "/vertices/2")]


def brute_force(points, tolerance):
    """The lowest index within tolerance of each point (itself included), comparing all pairs."""
    points = np.asarray(points, np.float64)
    finite = np.isfinite(points).all(axis=1)
    lowest = np.arange(len(points))
    for j in np.flatnonzero(finite):
        distance = np.sqrt(((points - points[j]) ** 2).sum(axis=1))
        lowest[j] = np.flatnonzero(finite & (distance <= tolerance))[0]
    return lowest


@settings(max_examples=100)
@given(
    # Coordinates on a lattice of about 70 steps of diagonal: tolerances of 0 to 7 steps.
    arrays(np.int8, st.tuples(st.integers(2, 60), st.just(3)), elements=st.integers(-20, 20)),
    st.sampled_from([0.0, 0.02, 0.05, 0.1]),
    st.floats(1e-3, 1e3),
    st.integers(0, 3),
)
def test_the_grid_search_agrees_with_comparing_all_pairs(steps, relative, scale, nans):
    points = (steps.astype(np.float64) * 0.05 * scale).astype(np.float32)
    points[:nans, 0] = np.nan
    facts = Facts(Model(vertices=points), Options(coincident_tolerance=relative))
    assert facts.coincident_with.tolist() == brute_force(points, facts.coincident_tolerance).tolist()


def test_fix_welds_a_seam_and_leaves_the_spare_vertices_for_ava205():
    # Two 1 x 1 sheets side by side, the second with its own copies of the seam vertices 1 and 3.
    vertices = np.array(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0], [2, 1, 0]], np.float32
    )
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 3, 2], [4, 5, 7, 6]]))
    model.bones = [Bone(name=b"b", vertices=[4, 6, 7])]
    assert found(model) == [("AVA206", "/vertices/4"), ("AVA206", "/vertices/6")]
    assert len(found(model, codes=("AVA214",))) == 8
    after = fixed_by(rule, model)
    assert after.patches.corners.tolist() == [[0, 1, 3, 2], [1, 5, 7, 3]]
    assert after.bones[0].vertices.tolist() == [1, 3, 7]
    assert np.array_equal(after.vertices, vertices)
    assert found(after) == [("AVA206", "/vertices/4"), ("AVA206", "/vertices/6")]  # still there, now unused
    assert found(after, codes=("AVA205",)) == [("AVA205", "/vertices/4"), ("AVA205", "/vertices/6")]
    assert len(found(after, codes=("AVA214",))) == 6  # the seam is now a shared edge


def test_a_tolerance_beyond_the_diagonal_makes_every_finite_vertex_coincide():
    model = with_vertices(samples.grid(2, 2), (np.nan, 0, 0))
    assert found(model, Options(coincident_tolerance=1.0)) == [("AVA206", f"/vertices/{i}") for i in range(1, 9)]
    ctx = Context(model, Options(coincident_tolerance=1.0))
    assert {p.data["into"] for p in each_problem(rule.check(ctx))} == {0}


@settings(max_examples=40)
@given(
    # Few distinct lattice positions for many points: crowds of identical positions in one cell.
    arrays(np.int8, st.tuples(st.integers(20, 300), st.just(3)), elements=st.integers(-2, 2)),
    st.sampled_from([0.0, 0.05, 0.2]),
)
def test_crowds_of_identical_positions_agree_with_comparing_all_pairs(steps, relative):
    points = np.vstack([steps.astype(np.float32), [[40, 40, 40]]]).astype(np.float32)
    facts = Facts(Model(vertices=points), Options(coincident_tolerance=relative))
    assert facts.coincident_with.tolist() == brute_force(points, facts.coincident_tolerance).tolist()

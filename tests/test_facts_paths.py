"""The shared analyses (``avalint.analysis.facts``) give the answers of plain, element-by-element readings of the
spec, whichever of their paths a model takes (the shortcuts of clean models, the general ones)."""

from __future__ import annotations

import math
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avalint.analysis import facts as facts_module
from avalint.analysis.facts import Facts
from avalint.analysis.rule import Options
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.model import Model

# Values an interior coordinate is set to: equal-looking zeros, a float32 overflow, non-finite values.
ODD_VALUES = st.sampled_from([0.0, -0.0, 1e-30, 0.5, 3e38, -3e38, math.inf, -math.inf, math.nan])


@st.composite
def small_models(draw: st.DrawFn) -> Model:
    """A small grid, some of it flipped, its interior points moved and its corners changed."""
    model = samples.grid(draw(st.integers(1, 4)), draw(st.integers(1, 3)))
    patches = model.patches
    count, vertices = len(patches), len(model.vertices)
    for patch in draw(st.lists(st.integers(0, count - 1), max_size=3)):
        patches.corners[patch] = patches.corners[patch][::-1]  # walks its edges the other way (AVA213)
    for _ in range(draw(st.integers(0, 4))):
        patch, control, axis = draw(st.integers(0, count - 1)), draw(st.integers(0, 11)), draw(st.integers(0, 2))
        value = draw(st.one_of(ODD_VALUES, st.floats(-2, 2, width=32)))
        patches.controls[patch, control, axis] = value
    for _ in range(draw(st.integers(0, 3))):
        patch, corner = draw(st.integers(0, count - 1)), draw(st.integers(0, 3))
        patches.corners[patch, corner] = draw(st.integers(-1, vertices))  # repeated, shared three times, invalid
    return model


def _patch_edges(corners: list[int], vertices: int) -> list[tuple[int, int, int]] | None:
    """(side, start, end) of the edges a patch brings to edge analysis, or None when it is left out."""
    if not all(0 <= c < vertices for c in corners):
        return None
    edges = [(side, corners[side], corners[(side + 1) % 4]) for side in range(4)]
    edges = [edge for edge in edges if edge[1] != edge[2]]  # a collapsed edge is skipped
    pairs = [frozenset(edge[1:]) for edge in edges]
    return None if len(set(pairs)) < len(pairs) else edges  # one pair twice: left out altogether


def _reference_shared(model: Model) -> list[tuple]:
    """R9 read literally: every unordered vertex pair of exactly two edges, in key order, with the
    distances of corresponding interior points (reversed for opposite walking directions)."""
    vertices = len(model.vertices)
    uses: dict[tuple[int, int], list[tuple[int, int, int, int]]] = {}
    for patch, corners in enumerate(model.patches.corners.tolist()):
        for side, start, end in _patch_edges(corners, vertices) or []:
            uses.setdefault((min(start, end), max(start, end)), []).append((patch, side, start, end))
    found = []
    for key in sorted(uses):
        if len(uses[key]) != 2:
            continue
        (first, first_side, start, end), (second, second_side, second_start, _) = uses[key]
        same = start == second_start
        ours = model.patches.controls[first, list(L.EDGE_INTERIOR[first_side])].astype(np.float64)
        theirs = model.patches.controls[second, list(L.EDGE_INTERIOR[second_side])].astype(np.float64)
        with np.errstate(invalid="ignore"):
            difference = ours - (theirs if same else theirs[::-1])
            distance = np.sqrt(np.einsum("ki,ki->k", difference, difference)).tolist()
        found.append((first, first_side, second, second_side, same, start, end, distance))
    return found


def _shared(model: Model) -> list[tuple]:
    shared = Facts(model, Options()).shared
    columns = (shared.first, shared.first_side, shared.second, shared.second_side, shared.same_direction)
    rows = zip(*(column.tolist() for column in columns), shared.start.tolist(), shared.end.tolist(), strict=True)
    return [(*row, distance) for row, distance in zip(rows, shared.distance.tolist(), strict=True)]


def _same(found: list[tuple], expected: list[tuple]) -> bool:
    """Equal, NaN distances included (NaN is where an interior point is not finite)."""
    return len(found) == len(expected) and all(
        a[:-1] == b[:-1] and np.array_equal(a[-1], b[-1], equal_nan=True) for a, b in zip(found, expected, strict=True)
    )


PATHS = {
    "small": {"SMALL_PATCHES": facts_module.SMALL_PATCHES},
    "general": {"SMALL_PATCHES": 0, "_COMBINED_FROM": 0},  # edge keys carrying their positions
    "argsort": {"SMALL_PATCHES": 0, "_KEY_BITS": 0},  # no room for the positions: sorted apart
}


@pytest.mark.parametrize("path", list(PATHS))
@settings(max_examples=150)
@given(model=small_models())
def test_shared_edges_and_their_distances_are_those_of_the_spec(model, path):
    assert len(model.patches) <= facts_module.SMALL_PATCHES
    with mock.patch.multiple(facts_module, **PATHS[path]):
        assert _same(_shared(model), _reference_shared(model))


@settings(max_examples=60)
@given(small_models())
def test_only_the_pairs_listed_unequal_are_measured_and_the_others_are_zero_apart(model):
    shared = Facts(model, Options()).shared
    unequal = set(shared.unequal.tolist())
    for pair, (first_gap, second_gap) in enumerate(shared.distance.tolist()):
        assert pair in unequal or (first_gap == 0.0 and second_gap == 0.0)


@settings(max_examples=40)
@given(small_models(), st.sampled_from([1, 2, 3, 5]))
def test_slices_of_any_size_give_the_same_pairs_and_distances(model, size):
    expected = _shared(model)
    with mock.patch.object(facts_module, "_PAIRS_AT_ONCE", size), mock.patch.object(facts_module, "SMALL_PATCHES", 0):
        assert _same(_shared(model), expected)


def test_a_clean_model_measures_no_shared_edge():
    shared = Facts(samples.grid(3, 3), Options()).shared
    assert len(shared) == 12 and len(shared.unequal) == 0
    assert "distance" not in shared.__dict__


@st.composite
def odd_models(draw: st.DrawFn) -> Model:
    """``small_models`` with some vertices and attributes set to odd values too."""
    model = draw(small_models())
    for _ in range(draw(st.integers(0, 3))):
        vertex, axis = draw(st.integers(0, len(model.vertices) - 1)), draw(st.integers(0, 2))
        model.vertices[vertex, axis] = draw(ODD_VALUES)
    for _ in range(draw(st.integers(0, 3))):
        patch, column = draw(st.integers(0, len(model.patches) - 1)), draw(st.integers(0, 15))
        model.patches.attributes[patch, column] = draw(st.one_of(ODD_VALUES, st.floats(-2, 2, width=32)))
    if draw(st.booleans()):
        model.patches = model.patches.take(np.r_[np.arange(len(model.patches)), [0]])  # a duplicate (AVA204)
    return model


def _summary(model: Model) -> dict:
    """What the clean-model checks decide, and what the rules that read them find."""
    from avalint.analysis.engine import Settings, check_model

    facts = Facts(model, Options())
    found = check_model(model, Settings(frozenset({"AVA203", "AVA204", "AVA205", "AVA211", "AVA212", "AVA213"})))
    return {
        "corners": facts.all_corners_valid,
        "distinct": facts.all_patches_distinct,
        "used": facts.all_vertices_used,
        "found": [(d.code, d.pointer, d.message) for d in found],
    }


@settings(max_examples=100)
@given(odd_models())
def test_the_checks_of_a_small_model_decide_as_the_general_ones(model):
    assert len(model.patches) <= facts_module.SMALL_PATCHES  # the Python lists
    with mock.patch.object(facts_module, "SMALL_PATCHES", 0):  # the arrays, whatever the size
        general = _summary(model)
    assert _summary(model) == general
    assert general["distinct"] == all(len(set(c)) == 4 for c in model.patches.corners.tolist())
    if Facts(model, Options()).edges_clean:
        assert not [code for code, _, _ in general["found"] if code in ("AVA211", "AVA212", "AVA213")]


def test_a_small_clean_model_is_known_clean_without_the_edge_table():
    for model in (samples.cube(), samples.grid(4, 3)):
        facts = Facts(model, Options())
        assert facts.edges_clean and "edges" not in facts.__dict__
    flipped = samples.cube()
    flipped.patches.corners[0] = flipped.patches.corners[0][::-1]
    assert not Facts(flipped, Options()).edges_clean


def test_an_edge_of_three_patches_is_not_clean_though_each_two_of_them_look_so():
    from avalint.analysis.engine import Settings, check_model

    # A fin on the edge 1-4 of grid(2, 1): walked 1 -> 4, 4 -> 1, 1 -> 4, with the same interior points.
    vertices = np.vstack([samples.grid(2, 1).vertices, [[1, 0, 1], [1, 1, 1]]]).astype(np.float32)
    model = Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 4, 3], [1, 2, 5, 4], [1, 4, 7, 6]]))
    assert not Facts(model, Options()).edges_clean
    assert [d.code for d in check_model(model, Settings(frozenset({"AVA212"})))] == ["AVA212"]


@settings(max_examples=100)
@given(odd_models())
def test_the_extremes_decide_finiteness_and_give_the_bounding_box(model):
    facts = Facts(model, Options())
    vertices, attributes = model.vertices, model.patches.attributes
    assert facts.vertices_finite == bool(np.isfinite(vertices).all())
    assert facts.attributes_finite == bool(np.isfinite(attributes).all())
    finite = vertices[np.isfinite(vertices).all(axis=1)].astype(np.float64)
    if len(finite):
        low, high = finite.min(axis=0), finite.max(axis=0)
        assert np.array_equal(facts.bounds[0], low) and np.array_equal(facts.bounds[1], high)
        assert facts.diagonal == float(np.linalg.norm(high - low))
    else:
        assert facts.bounds is None and facts.diagonal == 0.0


def _lowest_near(points: np.ndarray, tolerance: float) -> list[int]:
    """AVA206 by the definition: each finite point's lowest finite neighbour within tolerance, itself if none."""
    wide = points.astype(np.float64)
    finite = np.isfinite(wide).min(axis=1)
    apart = np.sqrt(((wide[:, None, :] - wide[None, :, :]) ** 2).sum(axis=2))
    near = (apart <= tolerance) & finite[:, None] & finite[None, :]
    np.fill_diagonal(near, True)
    return near.argmax(axis=0).tolist()


@settings(max_examples=60)
@given(
    st.integers(facts_module.ALL_PAIRS + 1, 200),
    st.integers(0, 2**32 - 1),
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 10**6), st.floats(0.2, 1.8)), min_size=1, max_size=6),
    st.sampled_from([1e-6, 1e-3, 0.02]),
)
def test_vertices_apart_in_every_grid_or_not_agree_with_comparing_all_pairs(count, seed, moves, relative):
    rng = np.random.default_rng(seed)
    points = rng.random((count, 3)).astype(np.float32)
    tolerance = Facts(Model(vertices=points), Options(coincident_tolerance=relative)).coincident_tolerance
    for source, step, factor in moves:  # a point moved to about the tolerance from another: just within or beyond
        source %= count
        target = (source + 1 + step % (count - 1)) % count
        direction = rng.standard_normal(3)
        points[target] = points[source] + direction / np.linalg.norm(direction) * tolerance * factor
    facts = Facts(Model(vertices=points), Options(coincident_tolerance=relative))
    assert facts.coincident_with.tolist() == _lowest_near(points, facts.coincident_tolerance)


@settings(max_examples=40)
@given(
    st.integers(facts_module.ALL_PAIRS + 1, 240),
    st.integers(0, 2**32 - 1),
    st.integers(0, 40),
    st.integers(0, 5),
    st.sampled_from([1e-4, 0.01]),
)
def test_the_search_over_the_vertices_sharing_a_cell_agrees_with_comparing_all_pairs(
    count, seed, pairs, non_finite, relative
):
    """Many shared cells (past the few compared one by one), crowds of identical positions and
    non-finite vertices: looking only at the vertices that share a cell finds what all pairs find."""
    rng = np.random.default_rng(seed)
    points = rng.random((count, 3)).astype(np.float32)
    tolerance = Facts(Model(vertices=points), Options(coincident_tolerance=relative)).coincident_tolerance
    for _ in range(pairs):
        source, target = rng.choice(count, 2, replace=False)
        direction = rng.standard_normal(3)
        points[target] = points[source] + direction / np.linalg.norm(direction) * tolerance * rng.uniform(0, 1.5)
    if pairs:
        points[rng.choice(count, min(count, 8), replace=False)] = points[0]  # a crowd on one position
    points[rng.choice(count, non_finite, replace=False)] = np.nan
    facts = Facts(Model(vertices=points), Options(coincident_tolerance=relative))
    assert facts.coincident_with.tolist() == _lowest_near(points, facts.coincident_tolerance)


def _reference_clean(model: Model) -> bool:
    """``edges_clean`` read literally: a small model whose patches all have four valid, distinct corners and
    finite control points, where every unordered vertex pair is walked by at most two edges, oppositely,
    with equal interior points in reversed order (R9)."""
    corners = model.patches.corners.tolist()
    controls = model.patches.controls
    if len(corners) > facts_module.SMALL_PATCHES or not np.isfinite(controls).all():
        return False
    if not all(len(set(c)) == 4 and all(0 <= v < len(model.vertices) for v in c) for c in corners):
        return False
    uses: dict[frozenset[int], list[tuple[int, int, int]]] = {}
    for patch, c in enumerate(corners):
        for side, (at, to) in enumerate(L.EDGE_CORNERS):
            uses.setdefault(frozenset((c[at], c[to])), []).append((patch, side, c[at]))
    for walks in uses.values():
        if len(walks) > 2:
            return False
        if len(walks) == 2:
            (first, first_side, first_start), (second, second_side, second_start) = walks
            if first_start == second_start:
                return False
            ours = controls[first, list(L.EDGE_INTERIOR[first_side])]
            theirs = controls[second, list(L.EDGE_INTERIOR[second_side])][::-1]
            if not (ours == theirs).all():
                return False
    return True


@settings(max_examples=150)
@given(odd_models())
def test_a_small_model_is_known_clean_exactly_when_a_literal_reading_says_so(model):
    assert Facts(model, Options()).edges_clean == _reference_clean(model)


def test_the_literal_reading_of_clean_edges_tells_the_cases_apart():
    fin = np.vstack([samples.grid(2, 1).vertices, [[1, 0, 1], [1, 1, 1]]]).astype(np.float32)
    flipped, moved = samples.cube(), samples.cube()
    flipped.patches.corners[0] = flipped.patches.corners[0][::-1]
    moved.patches.controls[0, L.EDGE_INTERIOR[0][0], 2] += 0.5
    cases = {
        "cube": (samples.cube(), True),
        "grid": (samples.grid(4, 3), True),
        "flipped": (flipped, False),
        "moved": (moved, False),
        "fin": (Model(vertices=fin, patches=samples.patches_for(fin, [[0, 1, 4, 3], [1, 2, 5, 4], [1, 4, 7, 6]])),
                False),
    }
    for name, (model, clean) in cases.items():
        assert _reference_clean(model) is clean, name
        assert Facts(model, Options()).edges_clean is clean, name

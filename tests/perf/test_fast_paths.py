"""The fast paths of the shared analyses give the answers of the general ones."""

from __future__ import annotations

import os
from pathlib import Path
from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from avalint.analysis import facts as facts_module
from avalint.analysis.facts import Facts, column_extremes
from avalint.analysis.rule import Options
from avalint.format.model import Model
from avalint.workspace.config import relative_to_root

# Lattice coordinates, as in the AVA206 grid-search property: few distinct positions, many ties.
LATTICE = arrays(np.int8, st.tuples(st.integers(2, 60), st.just(3)), elements=st.integers(-6, 6))
TOLERANCES = st.sampled_from([0.0, 0.02, 0.05, 0.1, 0.3])


def _coincident(points: np.ndarray, relative: float) -> list[int]:
    return Facts(Model(vertices=points), Options(coincident_tolerance=relative)).coincident_with.tolist()


@settings(max_examples=60)
@given(LATTICE, TOLERANCES, st.integers(0, 3))
def test_comparing_all_pairs_of_a_small_model_agrees_with_the_grid_search(steps, relative, nans):
    points = (steps.astype(np.float64) * 0.05).astype(np.float32)
    points[:nans, 1] = np.nan
    assert len(points) <= facts_module.ALL_PAIRS  # the small-model path
    with mock.patch.object(facts_module, "ALL_PAIRS", 0):  # the grids, whatever the size
        grid = _coincident(points, relative)
    assert _coincident(points, relative) == grid


@settings(max_examples=60)
@given(
    st.integers(1, 700),
    st.sampled_from([1, 2, 3, 16, 85, 86, 300]),
    st.integers(0, 2**32 - 1),
    st.booleans(),
)
def test_column_extremes_are_the_minimum_and_maximum_of_each_column(rows, width, seed, nan):
    values = np.random.default_rng(seed).standard_normal((rows, width)).astype(np.float32)
    if nan:
        values[seed % rows, seed % width] = np.nan
    low, high = column_extremes(values)
    assert low.dtype == values.dtype and low.shape == (width,)
    assert np.array_equal(low, values.min(axis=0), equal_nan=True)
    assert np.array_equal(high, values.max(axis=0), equal_nan=True)


def _pathlib_relative(path: str, root: Path) -> str:
    absolute = Path(os.path.abspath(path))
    try:
        return absolute.relative_to(root).as_posix()
    except ValueError:
        return absolute.as_posix()


PARTS = st.sampled_from(["", ".", "..", "a", "b", "a b", "ab", "x.ava"])
PATHS = st.builds(lambda lead, parts: lead + "/".join(parts), st.sampled_from(["", "/", "//", "///"]),
                  st.lists(PARTS, max_size=4))


@settings(max_examples=200)
@given(PATHS, PATHS)
def test_paths_relative_to_the_root_are_pathlibs(path, root):
    if not path:
        path = "."
    assert relative_to_root(path, Path(root or ".")) == _pathlib_relative(path, Path(root or "."))


def test_bones_listing_each_vertex_once_are_not_sorted(monkeypatch):
    from avalint.analysis.engine import check_bytes
    from avalint.format import samples
    from avalint.format.encode import dumps

    model = samples.grid(6, 6)
    model.bones = samples.bones_covering(len(model.vertices), 5)
    data = dumps(model)
    sorts: list[int] = []
    real = np.lexsort
    monkeypatch.setattr(np, "lexsort", lambda *args, **kwargs: sorts.append(1) or real(*args, **kwargs))
    assert check_bytes(data) == []
    assert sorts == []  # AVA503 and AVA504 sorted every listing, twice, to find no repeat
    model.bones[1].vertices = np.append(model.bones[1].vertices, model.bones[0].vertices[0]).astype(np.int32)
    codes = [d.code for d in check_bytes(dumps(model))]
    assert codes == ["AVA504"] and sorts  # a vertex in two bones: the sorting search runs and finds it


def test_a_check_gathers_the_decoders_anomalies_once(monkeypatch):
    from avalint.analysis.engine import check_bytes
    from avalint.format import samples
    from avalint.format.encode import dumps
    from avalint.format.model import Model as ModelClass

    reads: list[int] = []
    real = ModelClass.anomalies

    def counting(self: ModelClass) -> list:
        reads.append(1)
        return real.fget(self)

    monkeypatch.setattr(ModelClass, "anomalies", property(counting))
    model = samples.with_textures(samples.cube(), {0: samples.mixed(16, 16, seed=1)})
    model.end_id = b"XXXX"
    assert [d.code for d in check_bytes(dumps(model))] == ["AVA105"]
    assert len(reads) == 1  # once for the dozen rules that report the decoder's anomalies


GLOBS = st.sampled_from(["build", "*.bak.ava", "a", "a/b", "**/b", "a/**", "a/*.ava", "/a", "b/", "x*", "?", "", "a b"])


@settings(max_examples=200)
@given(st.lists(GLOBS, max_size=4), PATHS, st.sampled_from(["b", "x.ava", "a", "a b", "build", "q.bak.ava"]))
def test_a_walked_entry_is_excluded_as_its_whole_path_would_be_past_its_directory(patterns, directory, name):
    from avalint.workspace.config import components, entry_excluded, glob_matches

    skip = len(components(directory).split("/")) if components(directory) else 0
    whole = any(glob_matches(pattern, f"{directory}/{name}", skip) for pattern in patterns)
    assert entry_excluded(patterns, components(directory), name) == whole

"""Small models take the fast paths: what cheap counts decide is not worked out element by element,
and what applies to a file (the rules to run, its configuration) is worked out once, not per file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from avalint import dumps
from avalint.analysis.engine import Settings, check_bytes, run_rules
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads


def write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)


def _checked_facts(model) -> tuple[list[str], dict]:
    """The codes found on ``model`` by the default rules, and the analyses that worked them out."""
    settings = Settings.default()
    ctx = Context(loads(dumps(model)), settings.options)
    return sorted(run_rules(ctx, settings.selected)), ctx.facts.__dict__


def test_a_cube_needs_no_per_corner_or_per_vertex_masks_nor_what_refers_to_its_vertices():
    codes, computed = _checked_facts(samples.cube())
    assert codes == []
    assert "all_corners_valid" in computed and "corner_valid" not in computed  # AVA201: min and max decide
    assert "coincident_with" in computed and "vertex_referenced" not in computed  # AVA206 found nothing
    assert "vertices_finite" in computed and "vertex_finite" not in computed  # one pass over the vertices


def test_the_fast_paths_still_find_what_they_skip_on_a_clean_model():
    model = samples.cube()
    model.patches.corners[2, 1] = 99  # AVA201
    model.vertices = np.concatenate([model.vertices, model.vertices[:1]])  # AVA206: vertex 8 on vertex 0
    codes, computed = _checked_facts(model)
    assert {"AVA201", "AVA206"} <= set(codes)
    assert "corner_valid" in computed and "vertex_referenced" in computed


def test_the_rules_run_follow_each_selection():
    model = samples.cube()
    model.end_id = b"XXXX"
    data = dumps(model)
    every = Settings.default()
    assert [d.code for d in check_bytes(data, every)] == ["AVA105"]
    assert check_bytes(data, Settings(every.selected - {"AVA105"})) == []
    assert [d.code for d in check_bytes(data, every)] == ["AVA105"]


def test_the_closest_configuration_is_looked_for_once_per_directory(project, invoke, monkeypatch):
    from avalint.workspace.config import ConfigFinder

    write(project / "avalint.toml", b'select = ["AVA105"]\n')
    write(project / "sub" / "avalint.toml", b'ignore = ["AVA105"]\n')
    model = samples.cube()
    model.end_id = b"XXXX"
    for index in range(30):
        write(project / "sub" / f"m{index}.ava", dumps(model))
    write(project / "top.ava", dumps(model))
    looked: list[str] = []
    real = ConfigFinder.closest

    def closest(self: ConfigFinder, directory: str) -> Path | None:
        looked.append(directory)
        return real(self, directory)

    monkeypatch.setattr(ConfigFinder, "closest", closest)
    monkeypatch.chdir(project)
    result = invoke("check", "--no-cache", "--output-format", "json", ".")
    assert [Path(d["file"]).as_posix() for d in json.loads(result.stdout)] == ["top.ava"]
    assert len(looked) <= 4  # the two directories, not each of the 31 files (twice)


def test_patches_with_distinct_corner_sets_are_not_sorted_for_duplicates(monkeypatch):
    sorts: list[int] = []
    real = np.argsort

    def counting(*args, **kwargs):
        sorts.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(np, "argsort", counting)
    only = Settings(frozenset({"AVA204"}))
    assert check_bytes(dumps(samples.cube()), only) == []
    assert sorts == []  # one sort of the order-free hashes finds no tie
    model = samples.cube()
    model.patches = model.patches.copy()
    model.patches.corners[5] = model.patches.corners[0][::-1]
    assert [d.code for d in check_bytes(dumps(model), only)] == ["AVA204"] and sorts


def test_uncracked_shared_edges_are_not_examined_pair_by_pair(monkeypatch):
    from avalint.format.codec import layout as L

    switches: list[int] = []
    real = np.errstate

    def counting(**kwargs):
        switches.append(1)
        return real(**kwargs)

    monkeypatch.setattr(np, "errstate", counting)
    only = Settings(frozenset({"AVA211"}))
    assert check_bytes(dumps(samples.cube()), only) == []
    clean = len(switches)
    switches.clear()
    model = samples.cube()
    model.patches = model.patches.copy()
    model.patches.controls[0, L.EDGE_INTERIOR[0][0]] += 0.25
    assert [d.code for d in check_bytes(dumps(model), only)] == ["AVA211"]
    assert clean < len(switches)  # only a pair apart beyond tolerance is looked at one by one

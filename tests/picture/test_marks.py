"""What a picture marks comes from the findings' structured data, carried from the rules (and the cache)."""

from __future__ import annotations

from pathlib import Path

import avalint
from avalint.analysis.engine import Settings
from avalint.reporting.picture.marks import marks_from
from avalint.workspace.cache import Cache

CORPUS = Path(__file__).resolve().parents[2] / "corpus" / "invalid"


def test_edge_findings_carry_their_patches_and_sides():
    (crack,) = avalint.check(CORPUS / "AVA211_edge_crack.ava")
    assert {k: crack.data[k] for k in ("first", "first_side", "second", "second_side")} == {
        "first": 0, "first_side": 1, "second": 1, "second_side": 3,
    }
    (flipped,) = avalint.check(CORPUS / "AVA213_inconsistent_orientation.ava")
    assert {"first", "first_side", "second", "second_side"} <= flipped.data.keys()
    (shared,) = avalint.check(CORPUS / "AVA212_non_manifold_edge.ava")
    assert len(shared.data["patches"]) == len(shared.data["sides"]) == 3


def test_marks_never_read_the_message():
    diagnostics = avalint.check(CORPUS / "AVA211_edge_crack.ava") + avalint.check(CORPUS / "AVA205_unused_vertex.ava")
    reworded = [d.replace(message="edge 2 of patch 7, vertex 3") for d in diagnostics]
    for marks in (marks_from(diagnostics), marks_from(reworded)):
        assert [(m.patch, m.side) for m in marks.edges] == [(0, 1), (1, 3)]
        assert [m.vertex for m in marks.vertices] == [diagnostics[-1].data["vertex"]]


def test_cached_findings_keep_their_data(tmp_path, monkeypatch):
    data = (CORPUS / "AVA211_edge_crack.ava").read_bytes()
    cache = Cache(tmp_path, version="test", fingerprint="f")
    first = cache.check(data, Settings.default(), "a.ava")

    def no_second_check(*args, **kwargs):
        raise AssertionError("the second run must come from the cache")

    monkeypatch.setattr("avalint.analysis.engine.check_bytes", no_second_check)
    again = Cache(tmp_path, version="test", fingerprint="f").check(data, Settings.default(), "a.ava")
    assert [d.data for d in again] == [d.data for d in first] and first[0].data["second_side"] == 3

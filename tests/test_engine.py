"""The engine: rule selection, stamping, and what it runs on a file whose decoding stopped."""

from __future__ import annotations

import numpy as np

import avalint
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.registry import rules
from avalint.format import samples


def _skinned_grid() -> bytes:
    model = samples.grid(3, 3)
    model.bones = samples.bones_covering(len(model.vertices), 2)
    return avalint.dumps(model)


def test_absence_rules_do_not_judge_a_file_cut_short():
    data = _skinned_grid()
    whole = check_bytes(data, Settings(frozenset(rules())))
    assert {d.code for d in whole} == {"AVA214"}  # a clean open sheet: only its border
    # Cut inside the last patch: vertices look unused and unassigned only because the rest is missing.
    cut = data[: len(data) - 4 - 200]
    codes = [d.code for d in check_bytes(cut, Settings(frozenset(rules())))]
    assert codes and set(codes) <= {"AVA103", "AVA104"}


def test_absence_rules_still_run_on_a_whole_file():
    model = samples.grid(2, 2)
    model.vertices = model.vertices.copy()
    data = avalint.dumps(model)
    model.patches = model.patches.take([0, 1, 2])  # the last patch's far corner is now unused
    codes = {d.code for d in check_bytes(avalint.dumps(model))}
    assert "AVA205" in codes and not {d.code for d in check_bytes(data)}


def test_only_absence_rules_wait_for_the_whole_file():
    waiting = {code for code, entry in rules().items() if entry.rule.needs_whole_file}
    assert waiting == {"AVA205", "AVA214", "AVA505"}


def test_no_fix_is_offered_in_a_file_that_fix_refuses():
    data = bytearray(avalint.dumps(samples.cube()))
    data[-4:] = b"XXXX"  # AVA105, safe to fix in a whole file
    whole = check_bytes(bytes(data))
    assert [(d.code, d.fix is not None) for d in whole] == [("AVA105", True)]
    data[0:1] = b"b"  # AVA101: fix refuses the file, so nothing in it is "fixable"
    refused = check_bytes(bytes(data))
    assert [(d.code, d.fix) for d in refused] == [("AVA101", None), ("AVA105", None)]


def test_the_bone_table_is_built_once_per_file_whatever_the_rules_reading_it(monkeypatch):
    """AVA206 and AVA502-AVA505 read the bones' vertex lists from one cached fact (facts.BoneVertices)."""
    from avalint.analysis import facts

    built = []
    original = facts.BoneVertices

    def counted(*fields):
        built.append(1)
        return original(*fields)

    monkeypatch.setattr(facts, "BoneVertices", counted)
    model = samples.grid(3, 3)
    model.bones = samples.bones_covering(len(model.vertices), 3)
    # A second claim of vertex 0 and an index out of range.
    model.bones[1].vertices = np.array([*model.bones[1].vertices.tolist(), 0, 99], np.int32)
    found = avalint.check(avalint.dumps(model), select=["AVA206", "AVA5"])
    assert {d.code for d in found} >= {"AVA502", "AVA504"}
    assert len(built) == 1

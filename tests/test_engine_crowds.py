"""A rule's crowd of findings (``Crowd``: one a vertex) is held as rows, and what it reports is exactly
what the same rows as single problems report: fields, data, order, fixes, caps and counts."""

from __future__ import annotations

import pickle
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avalint.analysis.engine import Keep, Settings, capped, check_model, diagnostics_of, run_rules
from avalint.analysis.rule import Context, Crowd, CrowdRow, Problem
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model

# Positions the extra vertices are drawn from: grid corners (so they coincide with used vertices and can be
# welded), a point of their own, one close to a corner (a distance in the message), and not finite (AVA202).
_POSITIONS = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (5.0, 5.0, 5.0), (1e-9, 0.0, 0.0), (-0.0, 0.0, 0.0),
              (np.nan, 0.0, 0.0), (np.inf, 1.0, 0.0)]


# Attribute values the edits set: not finite (AVA401), negative (AVA402 for magnitudes), above a colour's
# range (AVA403), and fine.
_VALUES = [np.nan, np.inf, -1.5, 2.0, 0.5]
_EDITS = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 15), st.integers(0, len(_VALUES) - 1)), max_size=10)


def _model(extra: list[int], decoded: bool, rigged: bool = False, broken_control: bool = False,
           edits: Sequence[tuple[int, int, int]] = ()) -> Model:
    """A 2 × 2 grid with ``extra`` vertices after its own; ``rigged``: a bone owning two of the grid's
    (the others used but unassigned: AVA505); ``broken_control``: a NaN control point (AVA202 beside
    its vertices' crowd); ``edits``: (patch, attribute, value) set."""
    grid = samples.grid(2, 2)
    points = np.array([_POSITIONS[i] for i in extra], np.float32).reshape(-1, 3)
    vertices = np.concatenate([grid.vertices, points])
    if extra and _POSITIONS[extra[0]][0] != _POSITIONS[extra[0]][0]:
        vertices[1] = np.nan  # a used vertex not finite as well
    bones = [Bone("root", vertices=[0, 4])] if rigged else []
    model = Model(vertices=vertices, patches=grid.patches, bones=bones)
    if broken_control:
        model.patches.controls[0, 0] = (np.nan, 0.0, 0.0)
    for patch, column, value in edits:
        model.patches.attributes[patch, column] = _VALUES[value]
    return loads(dumps(model)) if decoded else model


def _seen(found) -> list[tuple]:
    # repr: a NaN in data equals itself only as the same object
    return [(repr(d.to_dict()), repr(d.data), d.key, str(d)) for d in found]


def _plain(problem: Problem) -> Problem:
    """``problem`` made a problem of its own; a crowd's row without its offset, so that the engine locates
    its pointer in the layout (``pointer.locate``), apart from the crowd's column."""
    row = isinstance(problem, CrowdRow)
    return Problem(problem.pointer, problem.message, None if row else problem.offset,
                   None if row else problem.length, problem.fixable, dict(problem.data), problem.key)


def _single(model: Model, chosen: Settings):
    """The findings as the engine makes them of single problems (every crowd's rows made problems of
    their own)."""
    ctx = Context(model, chosen.options)
    found = {code: [_plain(p) for p in problems] for code, problems in run_rules(ctx, chosen.selected).items()}
    return diagnostics_of(found, model, "m.ava", chosen)


@settings(max_examples=120, deadline=None, derandomize=True)
@given(extra=st.lists(st.integers(0, len(_POSITIONS) - 1), max_size=12), decoded=st.booleans(),
       rigged=st.booleans(), broken_control=st.booleans(), edits=_EDITS,
       per_code=st.none() | st.integers(0, 4), per_file=st.none() | st.integers(0, 6))
def test_a_crowd_reports_what_its_rows_as_problems_report(extra, decoded, rigged, broken_control, edits, per_code,
                                                         per_file):
    model = _model(extra, decoded, rigged, broken_control, edits)
    chosen = Settings.default()
    single = _single(model, chosen)
    assert _seen(check_model(model, chosen, "m.ava")) == _seen(single)
    keep = Keep(per_code=per_code, per_file=per_file)
    held = check_model(model, Settings(chosen.selected, keep=keep), "m.ava")
    expected = capped(single, keep)
    assert _seen(held) == _seen(expected)
    assert held.omitted == expected.omitted


@settings(max_examples=40, deadline=None, derandomize=True)
@given(extra=st.lists(st.integers(0, len(_POSITIONS) - 1), max_size=12), rigged=st.booleans(),
       broken_control=st.booleans(), edits=_EDITS, data=st.data())
def test_a_fixers_rows_are_reported_as_the_same_problems_of_their_own(extra, rigged, broken_control, edits, data):
    """``run_rules`` gives a crowd's rows as ``CrowdRow`` problems (what a fix is given and reports as
    remaining): any of them, in any order, become the findings the same problems of their own give."""
    model = _model(extra, True, rigged, broken_control, edits)
    chosen = Settings.default()
    found = run_rules(Context(model, chosen.options), chosen.selected)
    picked = {code: data.draw(st.permutations(problems).flatmap(lambda p: st.just(p[:len(p) // 2 + 1])))
              for code, problems in found.items()}
    rows = diagnostics_of(picked, model, "m.ava", chosen)
    single = diagnostics_of({code: [_plain(p) for p in problems] for code, problems in picked.items()}, model,
                            "m.ava", chosen)
    assert _seen(rows) == _seen(single)
    assert any(isinstance(p, CrowdRow) for problems in found.values() for p in problems) or not extra


def test_crowd_rows_survive_a_pickle_with_the_crowd_written_once():
    """Findings cross processes pickled: equal after, and a crowd's columns are written once, not a
    message and pointer a finding."""
    model = _model([0] * 20_000, decoded=True)
    found = check_model(model, Settings.default(), "m.ava")
    assert len(found) == 40_000  # each extra vertex unused (AVA205) and coincident (AVA206)
    pickled = pickle.dumps(list(found))
    assert pickle.loads(pickled) == list(found)
    assert len(pickled) / len(found) < 60


def test_a_crowd_refuses_columns_that_do_not_fit_its_rows():
    explain = Problem  # anything callable: it is never reached
    with pytest.raises(ValueError, match="strictly increasing"):
        Crowd(3, explain, np.array([5, 4, 6]), 12)
    with pytest.raises(ValueError, match="one a row"):
        Crowd(3, explain, np.array([1, 2]), 12)
    with pytest.raises(ValueError, match="fixable"):
        Crowd(2, explain, np.array([1, 2]), 12, np.array([True]))


def test_a_finding_of_a_crowd_is_changed_only_by_a_copy():
    model = _model([0], decoded=True)
    found = check_model(model, Settings.default(), "m.ava")
    first = found[0]
    with pytest.raises(AttributeError):
        first.message = "changed"
    copy = first.replace(message="changed")
    assert copy.message == "changed" and first.message != "changed"
    assert copy.replace(message=first.message) == first
    with pytest.raises(TypeError, match="no field colour"):
        first.replace(colour="red")

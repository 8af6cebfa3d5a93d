"""``json_text`` writes what ``json.dumps(value, indent=2)`` writes, character for character."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avalint.core.jsontext import json_text

_SCALARS = (st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True, allow_infinity=True)
            | st.text())
_KEYS = st.text() | st.integers() | st.floats(allow_nan=False) | st.booleans() | st.none()
_VALUES = st.recursive(
    _SCALARS,
    lambda children: st.lists(children, max_size=4) | st.tuples(children, children)
    | st.dictionaries(_KEYS, children, max_size=4),
    max_leaves=30,
)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(value=_VALUES, indent=st.integers(0, 4))
def test_the_text_is_json_dumps_text(value, indent):
    assert json_text(value, indent) == json.dumps(value, indent=indent)


def test_a_diagnostic_object_and_what_json_refuses():
    entry = {"file": "bad\udcff.ava", "message": "é \x00 \u2028", "offset": None, "fix": {"a": [1.5, -0.0]},
             "data": {}, "list": [], "nan": float("nan")}
    assert json_text(entry) == json.dumps(entry, indent=2)
    for value in ({1, 2}, {(1, 2): 3}, object()):
        with pytest.raises(TypeError):
            json_text(value)
        with pytest.raises(TypeError):
            json.dumps(value, indent=2)

"""Any bytes, however hostile, salvage to a file that decodes fully or to nothing, never to an exception."""

from __future__ import annotations

import struct

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import avalint
from tests.salvage.models import models


def assert_salvages(data: bytes) -> None:
    result = avalint.fix(data, salvage=True)
    if result.salvage is None:  # not a salvage case: fix took it as it takes any file
        assert result.refused is None
        return
    if result.salvage.outcome == "nothing":
        assert result.data == data
    else:
        assert avalint.loads(result.data).complete


@settings(max_examples=300)
@given(st.binary(max_size=400))
@example(b"B" + bytes(4) + struct.pack("<ii", 1, -1) + bytes(100))
@example(b"B" + b"\xff" * 8 + bytes(60))
def test_any_bytes(data):
    assert_salvages(data)


@pytest.mark.slow
@settings(max_examples=200)
@given(models(), st.data())
def test_any_model_with_bytes_overwritten_or_cut(model, data):
    raw = bytearray(avalint.dumps(model))
    for _ in range(data.draw(st.integers(1, 3))):
        at = data.draw(st.integers(0, len(raw) - 1))
        raw[at:at + 4] = data.draw(st.binary(min_size=1, max_size=4))
    cut = data.draw(st.integers(0, len(raw)))
    assert_salvages(bytes(raw[:cut]))

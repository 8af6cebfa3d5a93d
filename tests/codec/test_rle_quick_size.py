"""The native encoded_size answers some rows from two bounds instead of planning them (R14).

The bounds meet on flat rows, noise and rows of pairs; everywhere else the row
is planned. Either way the size must be that of the reference planner, so these
rows are built from the runs where the bounds meet, or only just miss: single
bytes, pairs, runs of 3, and runs around multiples of 128 (129 = 1 mod 128 is
cheaper partly as a literal).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avalint.format.codec import rle

try:
    from avalint.format.codec import _packbits
except ImportError:
    BUILT = None
else:
    BUILT = rle.Backend("c", _packbits)

pytestmark = pytest.mark.skipif(BUILT is None, reason="C extension not built: its fast path is NOT checked in this run")

LENGTHS = st.sampled_from([1, 1, 1, 1, 2, 2, 2, 3, 4, 127, 128, 129, 130, 255, 256, 257, 258, 385])
runs = st.lists(st.tuples(st.integers(0, 3), LENGTHS), min_size=1, max_size=40)


def row_of(spec: list[tuple[int, int]]) -> bytes:
    """The row of these runs (neighbouring runs of the same value merge into one)."""
    return b"".join(bytes([value]) * length for value, length in spec)


@settings(max_examples=300, derandomize=True, deadline=None)
@given(st.lists(runs, min_size=1, max_size=4))
def test_native_size_of_run_built_rows_is_the_planned_size(specs):
    rows = [row_of(spec) for spec in specs]
    width = min(len(row) for row in rows)
    planes = np.frombuffer(b"".join(row[:width] for row in rows), np.uint8).reshape(len(rows), width)
    expected = rle.fallback.encoded_size(planes)
    assert BUILT.encoded_size(planes) == expected
    assert len(BUILT.encode_rows(planes)) == expected


@pytest.mark.parametrize(
    "row",
    [
        bytes(range(256)) * 2,  # noise-like: no two neighbours equal
        b"\x07" * 129,  # 128 + 1: a run and a one-byte literal
        b"\x07" * 257,
        b"\x01\x02\x02\x03",  # a pair inside a literal
        b"\x02\x02\x01",  # a pair before a literal
        b"\x01\x03\x03\x03\x02",  # a run of 3 between single bytes: the bounds miss
        bytes(range(127)) + b"\x09\x09" + bytes(range(100)),  # the literal crosses 128
    ],
)
def test_native_size_matches_the_reference_on_edge_rows(row):
    planes = np.frombuffer(row, np.uint8).reshape(1, -1)
    assert BUILT.encoded_size(planes) == rle.fallback.encoded_size(planes) == len(rle.fallback.encode_rows(planes))

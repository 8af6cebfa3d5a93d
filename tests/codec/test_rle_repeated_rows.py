"""The encoder reuses the encoding of a row equal to one of the four before it: same bytes as planning it."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from avalint.format.codec import rle

BACKENDS = [rle.fallback] + ([rle.native] if rle.native is not None else [])


def row_by_row(planes: np.ndarray) -> bytes:
    """Each row encoded on its own: nothing can be carried over from another row."""
    return b"".join(rle.fallback.encode_rows(planes[r : r + 1]) for r in range(len(planes)))


# A few distinct rows (flat, noisy, a run then a literal), then a sequence of picks among them:
# repeats at every lag from 1 to 6, so both sides of the four-row window are exercised.
distinct_rows = st.integers(1, 300).flatmap(
    lambda width: st.lists(st.binary(min_size=width, max_size=width), min_size=1, max_size=6)
)


@pytest.mark.parametrize("codec", BACKENDS, ids=lambda b: b.name)
@given(distinct_rows, st.lists(st.integers(0, 5), min_size=1, max_size=24))
def test_repeated_rows_encode_as_on_their_own(codec, rows, picks):
    planes = np.frombuffer(b"".join(rows[p % len(rows)] for p in picks), np.uint8).reshape(len(picks), -1)
    expected = row_by_row(planes)
    assert codec.encode_rows(planes) == expected
    assert codec.encoded_size(planes) == len(expected)


@pytest.mark.parametrize("codec", BACKENDS, ids=lambda b: b.name)
@pytest.mark.parametrize("lag", [1, 2, 3, 4, 5, 8])
def test_a_row_repeated_at_each_lag(codec, lag):
    rng = np.random.default_rng(lag)
    planes = rng.integers(0, 256, (16, 129), dtype=np.uint8)
    for r in range(lag, len(planes)):
        if r % 3 == 0:
            planes[r] = planes[r - lag]
    planes[:, 40:90] = 7  # a run inside each row, so rows are not all literals
    expected = row_by_row(planes)
    assert codec.encode_rows(planes) == expected
    assert codec.encoded_size(planes) == len(expected)

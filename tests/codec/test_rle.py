"""The PackBits texture codec (spec §1.2 R10–R12, §1.4 R14).

Spec vectors for each anomaly beside properties: round trips, optimality
against an independent dynamic programme, the tie-break rebuilt from its
statement, "any bytes -> a scan, never an exception", and native/fallback
parity.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import event, example, given, settings
from hypothesis import strategies as st

from avalint.format.codec import rle

BACKENDS = [rle.fallback] + ([rle.native] if rle.native is not None else [])
backends = pytest.mark.parametrize("codec", BACKENDS, ids=lambda b: b.name)

# The parity tests load the extension themselves, so they run even where
# AVALINT_NO_NATIVE makes avalint use the fallback (the second CI run).
try:
    from avalint.format.codec import _packbits
except ImportError:
    BUILT = None
else:
    BUILT = rle.Backend("c", _packbits)
needs_native = pytest.mark.skipif(
    BUILT is None,
    reason="C extension not built: native/fallback parity is NOT checked in this run",
)

PROPERTY = settings(max_examples=150, derandomize=True, deadline=None)
PARITY = settings(max_examples=200, derandomize=True, deadline=None)


def unpack(data: bytes) -> bytes:
    """A plain PackBits unpacker (R11), independent of the code under test."""
    out = bytearray()
    pos = 0
    while pos < len(data):
        n = data[pos] - 256 if data[pos] > 127 else data[pos]
        if n >= 0:
            out += data[pos + 1 : pos + 2 + n]
            pos += n + 2
        elif n > -128:
            out += data[pos + 1 : pos + 2] * (1 - n)
            pos += 2
        else:
            pos += 1
    return bytes(out)


def packets(data: bytes) -> list[int]:
    """Signed control bytes of a well-formed encoding, in order."""
    controls = []
    pos = 0
    while pos < len(data):
        n = data[pos] - 256 if data[pos] > 127 else data[pos]
        controls.append(n)
        pos += n + 2 if n >= 0 else (2 if n > -128 else 1)
    return controls


def equal_run(row: bytes, i: int) -> int:
    """Equal bytes starting at i, capped at 128."""
    k = 1
    while i + k < len(row) and k < 128 and row[i + k] == row[i]:
        k += 1
    return k


def suffix_optimum(row: bytes) -> list[int]:
    """best[i] = shortest encoding of row[i:], by trying every packet (O(n·128))."""
    n = len(row)
    best = [0] * (n + 1)
    for i in range(n - 1, -1, -1):
        options = [length + 1 + best[i + length] for length in range(1, min(128, n - i) + 1)]
        options += [2 + best[i + k] for k in range(2, equal_run(row, i) + 1)]
        best[i] = min(options)
    return best


def lexicographic_canonical(row: bytes) -> bytes:
    """R14 as stated: of the shortest encodings, the one with the
    lexicographically greatest packet lengths (longest packet first)."""
    best = suffix_optimum(row)
    out = bytearray()
    i = 0
    while i < len(row):
        run = equal_run(row, i)
        run_k = max((k for k in range(2, run + 1) if 2 + best[i + k] == best[i]), default=0)
        literal = max(
            (
                length
                for length in range(1, min(128, len(row) - i) + 1)
                if length + 1 + best[i + length] == best[i]
            ),
            default=0,
        )
        if run_k > literal:
            out += bytes([257 - run_k, row[i]])
            i += run_k
        else:
            out += bytes([literal - 1]) + row[i : i + literal]
            i += literal
    return bytes(out)


# Rows that exercise every packing decision: long runs, noise, pairs, and a
# two-letter alphabet full of ties.
segments = st.one_of(
    st.tuples(st.integers(0, 255), st.integers(1, 300)).map(lambda t: bytes([t[0]]) * t[1]),
    st.binary(min_size=1, max_size=200),
    st.lists(st.sampled_from(b"ab"), min_size=1, max_size=60).map(bytes),
)
rows = st.lists(segments, min_size=1, max_size=12).map(b"".join).map(lambda b: b[:1000])
dims = st.integers(1, 300)


def planes_of(data: bytes, width: int) -> np.ndarray:
    nrows = max(1, len(data) // width)
    flat = (data * (nrows * width // max(1, len(data)) + 1))[: nrows * width]
    return np.frombuffer(flat, dtype=np.uint8).reshape(nrows, width)


# --------------------------------------------------------------------------
# Canonical encoder (R14)


@pytest.mark.parametrize(
    ("row", "encoded"),
    [
        (b"", b""),
        (b"\x05", b"\x00\x05"),
        (b"\x05\x05", b"\xff\x05"),
        (b"aab", b"\x02aab"),  # tie: one literal of 3 beats run 2 + literal 1
        (b"\x09" * 300, b"\x81\x09\x81\x09\xd5\x09"),  # runs of 128, 128, 44
        (b"\x09" * 129, b"\x81\x09\x00\x09"),  # the longer packet comes first
        (bytes(range(200)), b"\x7f" + bytes(range(128)) + b"\x47" + bytes(range(128, 200))),
        (b"xyzaapqr", b"\x07xyzaapqr"),  # a pair inside noise stays literal
        (b"xyzaaapqr", b"\x08xyzaaapqr"),  # tie: 1 literal of 9 vs 3 + run 3 + 3
        (b"xyzaaaapqr", b"\x02xyz\xfda\x02pqr"),  # a run of 4 pays for the split
    ],
)
@backends
def test_encode_vectors(codec, row, encoded):
    planes = np.frombuffer(row, dtype=np.uint8).reshape(1, -1)
    assert codec.encode_rows(planes) == encoded
    assert codec.encoded_size(planes) == len(encoded)


def test_encode_row_empty():
    assert rle.encode_row(b"") == b""


@PROPERTY
@given(rows)
@example(b"\x00" * 1000)
@example(bytes(range(256)) * 3)
def test_encode_row_round_trips_and_never_emits_noop(row):
    encoded = rle.encode_row(row)
    assert unpack(encoded) == row
    assert -128 not in packets(encoded)


@pytest.mark.slow
@PROPERTY
@given(rows)
@example(b"ab" * 100 + b"aa" + b"ab" * 100)
def test_encode_row_is_shortest_with_the_documented_tie_break(row):
    encoded = rle.encode_row(row)
    assert len(encoded) == suffix_optimum(row)[0]
    assert encoded == lexicographic_canonical(row)


@PROPERTY
@given(st.binary(min_size=1, max_size=3000), dims)
def test_encode_rows_never_crosses_a_row(data, width):
    planes = planes_of(data, width)
    encoded = rle.encode_rows(planes)
    pieces = [rle.encode_row(row) for row in planes]
    assert encoded == b"".join(pieces)
    for piece, row in zip(pieces, planes, strict=True):
        assert unpack(piece) == row.tobytes()
    assert rle.encoded_size(planes) == len(encoded)


@PROPERTY
@given(st.binary(min_size=1, max_size=2000), st.integers(1, 40))
def test_canonical_texture_scans_ok_and_decodes_both_ways(data, width):
    height = max(1, len(data) // (4 * width))
    planes = planes_of(data * (4 * width), width)[: 4 * height]
    encoded = rle.encode_rows(planes)
    assert rle.scan(encoded, width, height).ok
    assert np.array_equal(rle.decode_rows(encoded, width, height), planes)
    assert np.array_equal(rle.decode_stream(encoded, width, height), planes)


def test_encode_rows_rejects_what_is_not_uint8_rows():
    with pytest.raises(TypeError):
        rle.encode_rows(np.zeros((2, 2), dtype=np.int32))
    with pytest.raises(TypeError):
        rle.encode_rows(np.zeros(4, dtype=np.uint8))


def test_encode_rows_accepts_non_contiguous_planes():
    planes = np.arange(64, dtype=np.uint8).reshape(8, 8)[:, ::2]
    assert rle.encode_rows(planes) == rle.encode_rows(planes.copy())


# --------------------------------------------------------------------------
# scan: one hand-built chunk per anomaly (R10–R12)


def _scan_fields(s):
    return (
        s.row_offsets.tolist(),
        s.overruns.tolist(),
        s.noops.tolist(),
        s.consumed,
        s.rows_complete,
        s.truncated_offset,
        s.missing,
        s.slack,
        s.stream_exact,
        s.ok,
    )


CLEAN_3x1 = bytes(
    [0x02, 1, 2, 3]  # red: literal of 3
    + [0xFE, 9]  # green: run of 3
    + [0x00, 4, 0xFF, 5]  # blue: literal of 1, run of 2
    + [0xFE, 0xFF]  # alpha: run of 3
)


@backends
def test_scan_clean(codec):
    s = codec.scan(CLEAN_3x1, 3, 1)
    assert _scan_fields(s) == ([0, 4, 6, 10], [], [], 12, 4, None, 0, 0, False, True)
    assert (s.width, s.height, s.size) == (3, 1, 12)


@backends
def test_scan_overrun_reports_row_offset_and_excess(codec):
    data = bytes([0xFD, 7, 0x01, 1, 2, 0x02, 1, 2, 3, 0xFF, 8])
    s = codec.scan(data, 2, 1)
    assert s.overruns.tolist() == [[0, 0, 2], [2, 5, 1]]
    assert s.row_offsets.tolist() == [0, 2, 5, 9]
    assert (s.truncated_offset, s.slack, s.stream_exact, s.ok) == (None, 0, False, False)
    assert s.overruns.dtype == np.int64 and s.overruns.shape == (2, 3)


@backends
def test_scan_stream_packed_chunk_is_stream_exact(codec):
    # 2 x 1 texture (8 bytes) packed as one stream: a run of 4, a literal of 4.
    data = bytes([0xFD, 7, 0x03, 1, 2, 3, 4])
    s = codec.scan(data, 2, 1)
    assert _scan_fields(s) == (
        [0, 2, 7],
        [[0, 0, 2], [1, 2, 2]],
        [],
        7,
        2,
        7,
        4,
        0,
        True,
        False,
    )


@backends
def test_scan_stream_exact_skips_noops_to_the_end(codec):
    data = bytes([0xFD, 7, 0x80, 0x03, 1, 2, 3, 4, 0x80])
    s = codec.scan(data, 2, 1)
    assert s.noops.tolist() == [2, 8]
    assert s.stream_exact


@pytest.mark.parametrize(
    "data",
    [
        bytes([0xFD, 7]),  # the stream is short
        bytes([0xFD, 7, 0x03, 1, 2, 3, 4, 0x00, 5]),  # the stream is long
        bytes([0xFD, 7, 0x03, 1, 2, 3, 4, 0x00]),  # ends inside a packet
        bytes([0xFD, 7, 0xFB, 1]),  # a run crosses the texture end
    ],
)
@backends
def test_scan_overrun_not_stream_exact(codec, data):
    s = codec.scan(data, 2, 1)
    assert len(s.overruns) and not s.stream_exact


@backends
def test_scan_noops(codec):
    data = bytes([0x80, 0, 10, 0, 11, 0x80, 0x80, 0, 12, 0, 13])
    s = codec.scan(data, 1, 1)
    assert _scan_fields(s) == (
        [0, 3, 5, 9],
        [],
        [0, 5, 6],
        11,
        4,
        None,
        0,
        0,
        False,
        False,
    )


@backends
def test_scan_noop_in_slack_is_slack(codec):
    s = codec.scan(bytes([0, 1] * 4 + [0x80]), 1, 1)
    assert (s.noops.tolist(), s.slack, s.consumed, s.ok) == ([], 1, 8, False)


@backends
def test_scan_slack(codec):
    s = codec.scan(bytes([0, 1] * 4 + [7, 7, 7]), 1, 1)
    assert _scan_fields(s) == (
        [0, 2, 4, 6],
        [],
        [],
        8,
        4,
        None,
        0,
        3,
        False,
        False,
    )


@pytest.mark.parametrize(
    ("data", "width", "row_offsets", "rows_complete", "offset", "missing"),
    [
        (b"", 2, [0], 0, 0, 8),  # no data at all
        (bytes([0, 1, 0, 2]), 1, [0, 2, 4], 2, 4, 2),  # ends at a row start
        (bytes([2, 1, 2, 3, 2, 1, 2]), 3, [0, 4], 1, 4, 9),  # literal past the end
        (bytes([0xFF, 1, 0xFF]), 2, [0, 2], 1, 2, 6),  # run without its value
        (bytes([1, 1, 2]), 4, [0], 0, 3, 14),  # ends between packets of a row
        (bytes([1, 1, 2, 0x80]), 4, [0], 0, 4, 14),  # ... after a no-op
    ],
)
@backends
def test_scan_truncated(codec, data, width, row_offsets, rows_complete, offset, missing):
    s = codec.scan(data, width, 1)
    assert s.row_offsets.tolist() == row_offsets
    assert (s.rows_complete, s.truncated_offset, s.missing) == (rows_complete, offset, missing)
    assert (s.consumed, s.slack, s.ok) == (len(data), 0, False)


@pytest.mark.parametrize(("width", "height"), [(0, 1), (1, 0), (-1, 5), (3, -2)])
@backends
def test_bad_dimensions_raise_value_error(codec, width, height):
    with pytest.raises(ValueError):
        codec.scan(b"\x00\x01", width, height)
    with pytest.raises(ValueError):
        codec.decode_rows(b"\x00\x01", width, height)
    with pytest.raises(ValueError):
        codec.decode_stream(b"\x00\x01", width, height)


@backends
def test_unaddressable_dimensions_raise_value_error(codec):
    with pytest.raises(ValueError):
        codec.scan(b"", 1, sys.maxsize)
    with pytest.raises(ValueError):
        codec.decode_rows(b"", 2**40, 2**40)


@backends
def test_scan_huge_texture_without_allocating_it(codec):
    s = codec.scan(bytes([0x81, 0]) * 8, 2**31 - 1, 2**31 - 1)
    assert s.truncated_offset == 16 and s.missing == 4 * (2**31 - 1) ** 2 - 8 * 128


@backends
def test_scan_accepts_every_byte_buffer(codec):
    expected = codec.scan(CLEAN_3x1, 3, 1)
    doubled = bytes(b for b in CLEAN_3x1 for _ in range(2))
    for data in (
        bytearray(CLEAN_3x1),
        memoryview(CLEAN_3x1),
        memoryview(CLEAN_3x1).cast("i"),
        memoryview(doubled)[::2],
        np.frombuffer(CLEAN_3x1, dtype=np.uint8),
        np.frombuffer(doubled, dtype=np.uint8)[::2],
    ):
        assert codec.scan(data, 3, 1) == expected


@backends
def test_scan_arrays_are_read_only(codec):
    s = codec.scan(bytes([0xFD, 7, 0x80, 0x03, 1, 2, 3, 4]), 2, 1)
    for events in (s.row_offsets, s.overruns, s.noops):
        assert not events.flags.writeable


# --------------------------------------------------------------------------
# decode_rows and decode_stream


@backends
def test_decode_rows_clean(codec):
    expected = [[1, 2, 3], [9, 9, 9], [4, 5, 5], [255, 255, 255]]
    decoded = codec.decode_rows(CLEAN_3x1, 3, 1)
    assert decoded.dtype == np.uint8 and decoded.tolist() == expected
    assert codec.decode_stream(CLEAN_3x1, 3, 1).tolist() == expected


@backends
def test_decode_rows_clips_overruns_and_skips_noops(codec):
    data = bytes([0xFD, 7, 0x80, 0x01, 1, 2, 0x02, 1, 2, 3, 0xFF, 8])
    assert codec.decode_rows(data, 2, 1).tolist() == [[7, 7], [1, 2], [1, 2], [8, 8]]
    assert codec.decode_stream(data, 2, 1) is None


@backends
def test_decode_rows_zero_fills_truncation_and_ignores_slack(codec):
    assert codec.decode_rows(bytes([1, 1, 2]), 4, 1).tolist() == [
        [1, 2, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
    ]
    # The literal that runs past the data is not decoded, even in part.
    assert codec.decode_rows(bytes([0, 5, 3, 6, 7]), 2, 1).tolist() == [
        [5, 0],
        [0, 0],
        [0, 0],
        [0, 0],
    ]
    assert codec.decode_rows(bytes([0, 1] * 4 + [7, 7, 7]), 1, 1).tolist() == [[1]] * 4


@backends
def test_decode_stream_of_stream_packed_chunk(codec):
    data = bytes([0xFD, 7, 0x80, 0x03, 1, 2, 3, 4])
    assert codec.decode_stream(data, 2, 1).tolist() == [[7, 7], [7, 7], [1, 2], [3, 4]]
    assert codec.decode_rows(data, 2, 1).tolist() == [[7, 7], [1, 2], [0, 0], [0, 0]]


@pytest.mark.parametrize(
    "data",
    [
        b"",
        bytes([0xFD, 7, 0x03, 1, 2, 3, 4, 0x00, 5]),
        bytes([0xFD, 7, 0x03, 1, 2, 3]),
        bytes([0xFD, 7, 0x02, 1, 2, 3, 0xFF]),
    ],
)
@backends
def test_decode_stream_none_unless_exact(codec, data):
    assert codec.decode_stream(data, 2, 1) is None


@backends
def test_decode_stream_beyond_r12_is_none(codec):
    assert codec.decode_stream(bytes([0x81, 0]), 2**20, 2**20) is None


def stream_pack(flat: bytes, literal_len: int = 128, noop_every: int = 0) -> bytes:
    """Pack as one stream, packets free to cross rows (the AVA301 writer):
    runs where bytes repeat, literals of up to literal_len bytes elsewhere,
    and a no-op after every packet that ends at a multiple of noop_every."""
    out = bytearray()
    i = 0
    while i < len(flat):
        k = equal_run(flat, i)
        if k >= 2:
            out += bytes([257 - k, flat[i]])
        else:
            k = min(len(flat) - i, literal_len)
            out += bytes([k - 1]) + flat[i : i + k]
        i += k
        if noop_every and len(out) % noop_every == 0:
            out.append(0x80)
    return bytes(out)


@st.composite
def damaged_chunks(draw):
    """A texture packed row by row or as one stream, then damaged: bytes
    replaced, no-ops or stray bytes inserted, bytes deleted, slack appended,
    the end cut off. Reaches every anomaly, alone and together."""
    width = draw(st.one_of(st.integers(1, 8), dims))
    height = draw(st.one_of(st.integers(1, 8), dims))
    pattern = np.frombuffer(draw(rows), dtype=np.uint8)
    planes = np.resize(pattern, (4 * height, width))
    literal_len = draw(st.integers(1, 128))
    if draw(st.sampled_from(["rows", "rows", "stream"])) == "rows":
        chunk = bytearray(b"".join(stream_pack(row.tobytes(), literal_len) for row in planes))
    else:
        chunk = bytearray(stream_pack(planes.tobytes(), literal_len))
    for _ in range(draw(st.one_of(st.just(0), st.integers(1, 4)))):
        at = draw(st.integers(0, len(chunk)))
        kind = draw(st.sampled_from(["replace", "noop", "insert", "delete"]))
        value = draw(st.integers(0, 255))
        if kind == "noop":
            chunk.insert(at, 0x80)
        elif kind == "insert":
            chunk.insert(at, value)
        elif at < len(chunk):
            if kind == "replace":
                chunk[at] = value
            else:
                del chunk[at]
    chunk += draw(st.one_of(st.just(b""), st.binary(min_size=1, max_size=8)))
    del chunk[len(chunk) - draw(st.one_of(st.just(0), st.integers(1, 8))) :]
    return bytes(chunk), width, height


any_chunks = st.one_of(st.tuples(st.binary(max_size=3000), dims, dims), damaged_chunks())


@PROPERTY
@given(st.binary(min_size=1, max_size=600), st.integers(1, 30), st.integers(0, 7))
def test_stream_packed_chunk_round_trips_through_decode_stream(data, width, noop_every):
    height = max(1, len(data) // (4 * width))
    flat = (data * (4 * width * height))[: 4 * width * height]
    chunk = stream_pack(flat, noop_every=noop_every)
    s = rle.scan(chunk, width, height)
    assert s.stream_exact == (len(s.overruns) > 0)
    assert rle.decode_stream(chunk, width, height).tobytes() == flat


# --------------------------------------------------------------------------
# Any bytes -> a scan, never an exception


def event_anomalies(s: rle.TextureScan) -> None:
    """Label examples so --hypothesis-show-statistics shows what was reached."""
    for name, present in (
        ("overrun", len(s.overruns)),
        ("noop", len(s.noops)),
        ("truncated", s.truncated_offset is not None),
        ("slack", s.slack),
        ("stream_exact", s.stream_exact),
        ("ok", s.ok),
    ):
        if present:
            event(name)


@PROPERTY
@given(any_chunks)
@example((b"\x80" * 64, 1, 1))
@example((b"\x7f", 300, 300))
def test_any_chunk_scans_and_decodes(chunk):
    data, width, height = chunk
    s = rle.scan(data, width, height)
    event_anomalies(s)
    nrows = 4 * height
    if s.truncated_offset is None:
        assert s.rows_complete == len(s.row_offsets) == nrows
        assert s.consumed + s.slack == len(data) and s.missing == 0
    else:
        assert s.rows_complete == len(s.row_offsets) - 1 < nrows
        assert s.consumed == len(data) and s.slack == 0
        assert 0 < s.missing <= 4 * width * height
        assert s.row_offsets[-1] <= s.truncated_offset <= len(data)
    assert np.all(np.diff(s.row_offsets) > 0)
    assert all(data[offset] == 0x80 for offset in s.noops)
    for row, offset, excess in s.overruns:
        assert 0 <= row < nrows and excess > 0 and data[offset] != 0x80
    if s.stream_exact:
        assert len(s.overruns)
    decoded = rle.decode_rows(data, width, height)
    assert decoded.shape == (nrows, width) and decoded.dtype == np.uint8
    if s.missing:
        assert not decoded.reshape(-1)[-s.missing :].any()
    streamed = rle.decode_stream(data, width, height)
    assert streamed is None or streamed.tobytes() == unpack(data)


def test_planes_and_pixels():
    pixels = np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4)
    planes = rle.pixels_to_planes(pixels)
    assert planes.flags.c_contiguous and planes.shape == (8, 3)
    # R10: red, green, blue, alpha of row 0, then of row 1
    assert planes[1].tolist() == pixels[0, :, 1].tolist()
    assert planes[6].tolist() == pixels[1, :, 2].tolist()
    assert np.array_equal(rle.planes_to_pixels(planes, 3, 2), pixels)
    with pytest.raises(ValueError):
        rle.planes_to_pixels(planes, 2, 3)
    with pytest.raises(ValueError):
        rle.pixels_to_planes(np.zeros((2, 3, 3), dtype=np.uint8))


def test_channels():
    assert rle.CHANNELS == ("red", "green", "blue", "alpha")


# --------------------------------------------------------------------------
# The native extension against the reference implementation


@pytest.mark.parametrize(("value", "native"), [("1", False), ("yes", False), ("0", None)])
def test_no_native_switch(value, native):
    probe = "from avalint.format.codec import rle; print(rle.NATIVE)"
    env = dict(os.environ, AVALINT_NO_NATIVE=value)
    out = subprocess.run(
        [sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True
    ).stdout.strip()
    if native is None:  # "0" does not disable: the extension is used when it is built
        try:
            import avalint.format.codec._packbits  # noqa: F401
        except ImportError:
            native = False
        else:
            native = True
    assert out == str(native)


@pytest.mark.slow
@needs_native
@PARITY
@given(any_chunks)
@example((bytes([0xFD, 7, 0x80, 0x03, 1, 2, 3, 4]), 2, 1))
def test_native_matches_fallback_on_any_chunk(chunk):
    data, width, height = chunk
    native_scan = BUILT.scan(data, width, height)
    event_anomalies(native_scan)
    assert native_scan == rle.fallback.scan(data, width, height)
    assert np.array_equal(
        BUILT.decode_rows(data, width, height), rle.fallback.decode_rows(data, width, height)
    )
    native_stream = BUILT.decode_stream(data, width, height)
    fallback_stream = rle.fallback.decode_stream(data, width, height)
    assert (native_stream is None) == (fallback_stream is None)
    if native_stream is not None:
        assert np.array_equal(native_stream, fallback_stream)


@needs_native
@PARITY
@given(st.binary(min_size=1, max_size=600), st.integers(1, 30), st.integers(0, 7))
def test_native_matches_fallback_on_stream_packed_chunks(data, width, noop_every):
    height = max(1, len(data) // (4 * width))
    chunk = stream_pack((data * (4 * width * height))[: 4 * width * height], noop_every=noop_every)
    native_scan = BUILT.scan(chunk, width, height)
    event_anomalies(native_scan)
    assert native_scan == rle.fallback.scan(chunk, width, height)
    assert np.array_equal(
        BUILT.decode_stream(chunk, width, height),
        rle.fallback.decode_stream(chunk, width, height),
    )


@needs_native
@PARITY
@given(st.lists(rows, min_size=1, max_size=4).map(b"".join), dims)
def test_native_matches_fallback_on_encoding(data, width):
    planes = planes_of(data, width)[:8]
    assert BUILT.encode_rows(planes) == rle.fallback.encode_rows(planes)
    assert BUILT.encoded_size(planes) == rle.fallback.encoded_size(planes)


@needs_native
def test_native_kernels_check_their_arguments():
    from avalint.format.codec import _packbits

    with pytest.raises(ValueError):
        _packbits.decode_rows(b"", 2, 2, bytearray(15))
    with pytest.raises(ValueError):
        _packbits.decode_stream(b"", 2, 2, bytearray(17))
    with pytest.raises(ValueError):
        _packbits.scan(b"", 0, 1)
    with pytest.raises(ValueError):
        _packbits.scan(b"", 1, sys.maxsize // 2)
    with pytest.raises(ValueError):
        _packbits.encode_rows(b"abc", 2, 2)
    with pytest.raises(ValueError):
        _packbits.encoded_size(b"abc", -1, 2)
    with pytest.raises(TypeError):
        _packbits.decode_rows(b"", 1, 1, b"read-only")

"""The PackBits texture codec of AVA v1 (spec §1.2 R10–R12, §1.4 R14).

A texture of width W and height H is stored as 4·H *channel rows*: for each
pixel row y, its red, green, blue and alpha bytes, each row packed on its own
and each decoding to exactly W bytes (R10). A packet is a control byte n read
as signed 8 bits: 0…127 copies the next n + 1 bytes, −127…−1 repeats the next
byte 1 − n times, −128 is a no-op (R11).

Two readings of a chunk matter to the rules:

* the **per-row reading** (:func:`scan`, :func:`decode_rows`) reads each
  channel row packet by packet until it holds W bytes. A packet that would go
  past the row end is an *overrun*: it is clipped there and the next row starts
  at the next packet. No-ops are skipped. Data left after the last row is
  *slack*; data that ends first (between packets, inside a literal, or before a
  run's value byte) is *truncated* at that packet, which is not decoded at all.
* the **continuous-stream reading** (:func:`decode_stream`) reads the whole
  chunk as one packet stream, ignoring row boundaries and skipping no-ops. A
  chunk written by a packer that let packets cross rows is repaired by it when
  it yields exactly W·H·4 bytes and ends on the last byte (AVA301's safe fix).

A clipped packet is still consumed whole, so both readings walk the same packet
boundaries for as long as both go on; they differ only in where the bytes go.

The canonical encoding (R14, :func:`encode_row`) is the shortest PackBits
encoding of each channel row, never using −128. Ties are broken so that of all
shortest encodings the one whose sequence of packet lengths (pixel bytes per
packet) is lexicographically greatest is written: at each position, the
longest packet that still leads to the optimum. A run and a literal of the same length are
never both optimal (the run is cheaper), so this fixes every output byte.

The loops run in the optional C extension ``avalint.format.codec._packbits`` when it
is built; this module holds the reference implementation of the same kernels
in plain Python (:data:`fallback`), used when the extension is missing or
``AVALINT_NO_NATIVE`` is set to anything but ``""`` or ``"0"``. Both give
identical results for every input.
"""

from __future__ import annotations

import importlib
import operator
import os
import sys
from array import array
from collections import deque
from dataclasses import dataclass, fields

import numpy as np

from avalint.format.codec import layout as L

__all__ = [
    "CHANNELS",
    "MAX_EXPANSION",
    "MAX_PACKET",
    "NATIVE",
    "Backend",
    "TextureScan",
    "decode_rows",
    "decode_stream",
    "encode_row",
    "encode_rows",
    "encoded_size",
    "fallback",
    "native",
    "pixels_to_planes",
    "planes_to_pixels",
    "scan",
]

CHANNELS: tuple[str, ...] = ("red", "green", "blue", "alpha")

MAX_PACKET = 128  # R11: a literal or a run yields at most 128 bytes
MAX_EXPANSION = L.RLE_MAX_EXPANSION  # R12, defined once in layout


@dataclass(frozen=True, eq=False)
class TextureScan:
    """What the per-row reading found in one texture chunk (R10–R12).

    Offsets are relative to the start of the chunk. Channel row ``4*y + c``
    is channel ``CHANNELS[c]`` of pixel row ``y``.
    """

    width: int
    height: int
    size: int
    """The chunk's length in bytes."""
    row_offsets: np.ndarray
    """int64 start offset of every channel row the reading started, in order.
    A truncated chunk's last entry is the row it ran out in."""
    overruns: np.ndarray
    """int64 (k, 3): channel row, packet offset, and the bytes the packet would
    have produced past the row end."""
    noops: np.ndarray
    """int64 offsets of the −128 control bytes met by the reading (slack is not
    read, so a no-op there is not listed)."""
    consumed: int
    """Bytes read: ``size - slack``, or ``size`` when truncated."""
    rows_complete: int
    """Channel rows fully decoded: ``4 * height`` unless truncated."""
    truncated_offset: int | None
    """Offset of the packet (or row start) where the data ran out, or None."""
    missing: int
    """Pixel bytes not produced because of truncation (0 when not truncated)."""
    slack: int
    """Bytes left after the last channel row (0 when truncated)."""
    stream_exact: bool
    """True when there are overruns and the continuous-stream reading yields
    exactly ``4 * width * height`` bytes ending on the last byte of the chunk;
    always False without overruns."""

    @property
    def ok(self) -> bool:
        """No overrun, no no-op, not truncated and no slack."""
        return (
            len(self.overruns) == 0
            and len(self.noops) == 0
            and self.truncated_offset is None
            and self.slack == 0
        )

    def __eq__(self, other: object) -> bool:
        """Field by field, arrays by value (so, like an array, a scan is unhashable)."""
        if not isinstance(other, TextureScan):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name))
            if isinstance(getattr(self, f.name), np.ndarray)
            else getattr(self, f.name) == getattr(other, f.name)
            for f in fields(self)
        )


# --------------------------------------------------------------------------
# Reference kernels. Same signatures and results as avalint.format.codec._packbits;
# `data` is any contiguous byte buffer, `out` a writable one.


def _read_rows(data, width, nrows, out, row_offsets, overruns, noops):
    """The per-row reading (R10, R11); event lists may be None, out too.

    Returns (consumed, rows_complete, truncated_offset, produced).
    """
    size = len(data)
    pos = 0
    produced = 0
    for row in range(nrows):
        if row_offsets is not None:
            row_offsets.append(pos)
        filled = 0
        while filled < width:
            if pos >= size:
                return _ran_out(out, size, row, pos, produced)
            control = data[pos]
            if control == 0x80:  # -128: no-op
                if noops is not None:
                    noops.append(pos)
                pos += 1
                continue
            if control < 0x80:  # literal of control + 1 bytes
                count = control + 1
                if count > size - pos - 1:
                    return _ran_out(out, size, row, pos, produced)
                step = count + 1
            else:  # run of 1 - (control - 256) bytes
                count = 257 - control
                if size - pos < 2:
                    return _ran_out(out, size, row, pos, produced)
                step = 2
            take = count
            if count > width - filled:
                take = width - filled
                if overruns is not None:
                    overruns.extend((row, pos, count - take))
            if out is not None:
                if control < 0x80:
                    out[produced : produced + take] = data[pos + 1 : pos + 1 + take]
                else:
                    out[produced : produced + take] = data[pos + 1 : pos + 2] * take
            filled += take
            produced += take
            pos += step
    return pos, nrows, None, produced


def _ran_out(out, size, row, pos, produced):
    """Truncation at `pos` inside channel row `row`: the packet there is not
    decoded. Completed rows hold width bytes each, so out[:produced] is the
    decoded part and the rest, the missing bytes, reads as zero."""
    if out is not None:
        out[produced:] = bytes(len(out) - produced)
    return size, row, pos, produced


def _read_stream(data, total, out):
    """The continuous-stream reading: True when exactly `total` bytes come
    out and the last packet ends on the last byte; stops as soon as it cannot."""
    size = len(data)
    pos = 0
    produced = 0
    while pos < size:
        control = data[pos]
        if control == 0x80:
            pos += 1
            continue
        if control < 0x80:
            count = control + 1
            if count > size - pos - 1 or count > total - produced:
                return False
            if out is not None:
                out[produced : produced + count] = data[pos + 1 : pos + 1 + count]
            pos += count + 1
        else:
            count = 257 - control
            if size - pos < 2 or count > total - produced:
                return False
            if out is not None:
                out[produced : produced + count] = data[pos + 1 : pos + 2] * count
            pos += 2
        produced += count
    return produced == total


def _plan_row(row):
    """Shortest encoding of one channel row (R14): (its length, first packets).

    cost[i] is the length of the shortest encoding of row[i:], built from the
    end. A run of k equal bytes (2..128) costs 2, a literal of L bytes
    (1..128) costs L + 1. cost never increases with i, so only the longest
    run starting at i needs trying, and the best literal is
    min over j in [i+1, i+128] of (cost[j] + j) - i + 1, a sliding-window
    minimum kept in a monotone deque. Popping only strictly greater keys
    keeps the largest j among equal minima at the front: the longest literal.
    choice[i] is the packet chosen at i, L > 0 for a literal, -k for a run.
    """
    n = len(row)
    cost = [0] * (n + 1)
    key = [0] * (n + 1)  # cost[j] + j
    key[n] = n
    choice = [0] * n
    window: deque[int] = deque()
    run = 0  # equal bytes starting at i
    for i in range(n - 1, -1, -1):
        j = i + 1
        run = run + 1 if j < n and row[i] == row[j] else 1
        while window and key[window[-1]] > key[j]:
            window.pop()
        window.append(j)
        if window[0] > i + MAX_PACKET:
            window.popleft()
        j = window[0]
        literal_len = j - i
        best = key[j] - i + 1
        pick = literal_len
        if run >= 2:
            k = min(run, MAX_PACKET)
            run_cost = cost[i + k] + 2
            # The longer first packet wins a tie (lexicographic tie-break).
            if run_cost < best or (run_cost == best and k > literal_len):
                best = run_cost
                pick = -k
        cost[i] = best
        key[i] = best + i
        choice[i] = pick
    return cost[0], choice


def _emit_row(row, choice, out):
    i = 0
    n = len(row)
    while i < n:
        packet = choice[i]
        if packet > 0:
            out.append(packet - 1)
            out += row[i : i + packet]
            i += packet
        else:
            out.append(257 + packet)  # 1 - k as a byte: 0xFF..0x81, never 0x80
            out.append(row[i])
            i -= packet


def _check_planes_buffer(planes, width, nrows):
    if width < 0 or nrows < 0:
        raise ValueError(f"row width and count must be >= 0, got {width} and {nrows}")
    if len(planes) != width * nrows:
        raise ValueError(
            f"buffer holds {len(planes)} bytes, {nrows} rows of {width} bytes need {width * nrows}"
        )


class _PythonKernels:
    """Reference implementation of the ``_packbits`` functions."""

    @staticmethod
    def scan(data, width, height):
        data = bytes(data)
        row_offsets, overruns, noops = array("q"), array("q"), array("q")
        consumed, rows_complete, truncated_offset, produced = _read_rows(
            data, width, 4 * height, None, row_offsets, overruns, noops
        )
        stream_exact = bool(overruns) and _read_stream(data, 4 * width * height, None)
        return row_offsets, overruns, noops, consumed, rows_complete, truncated_offset, produced, stream_exact

    @staticmethod
    def decode_rows(data, width, height, out):
        out = memoryview(out).cast("B")
        _read_rows(bytes(data), width, 4 * height, out, None, None, None)

    @staticmethod
    def decode_stream(data, width, height, out):
        out = memoryview(out).cast("B")
        return _read_stream(bytes(data), len(out), out)

    @staticmethod
    def encode_rows(planes, width, nrows):
        planes = bytes(planes)
        _check_planes_buffer(planes, width, nrows)
        out = bytearray()
        recent: dict[bytes, bytes] = {}  # the last REUSE_ROWS rows -> their encodings
        for start in range(0, width * nrows, width or 1):
            row = planes[start : start + width]
            encoded = recent.get(row)
            if encoded is None:
                packed = bytearray()
                _emit_row(row, _plan_row(row)[1], packed)
                encoded = bytes(packed)
            out += encoded
            _remember(recent, row, encoded)
        return bytes(out)

    @staticmethod
    def encoded_size(planes, width, nrows):
        planes = bytes(planes)
        _check_planes_buffer(planes, width, nrows)
        total = 0
        recent: dict[bytes, int] = {}
        for start in range(0, width * nrows, width or 1):
            row = planes[start : start + width]
            size = recent.get(row)
            if size is None:
                size = _plan_row(row)[0]
            total += size
            _remember(recent, row, size)
        return total


# Channel rows interleave (row y of channel c is plane row 4y + c), so in flat
# areas and vertical gradients a row often equals one of the few before it; its
# encoding is then reused instead of planned again (the native kernels compare
# each row with the REUSE_ROWS rows before it; here the last REUSE_ROWS distinct rows).
REUSE_ROWS = 4


def _remember(recent: dict, row: bytes, value) -> None:
    recent.pop(row, None)
    recent[row] = value
    if len(recent) > REUSE_ROWS:
        del recent[next(iter(recent))]


# --------------------------------------------------------------------------
# The codec on a set of kernels.


def _chunk_array(data) -> np.ndarray:
    """bytes, bytearray, memoryview or uint8 ndarray -> 1-D contiguous uint8."""
    if isinstance(data, np.ndarray):
        if data.dtype != np.uint8:
            raise TypeError(f"texture bytes must be a uint8 array, not {data.dtype}")
        return np.ascontiguousarray(data).reshape(-1)
    view = memoryview(data)
    if not view.c_contiguous:
        view = memoryview(view.tobytes())
    return np.frombuffer(view, dtype=np.uint8)


def _check_dims(width, height, *, allocating: bool) -> tuple[int, int]:
    width, height = operator.index(width), operator.index(height)
    if width < 1 or height < 1:
        raise ValueError(f"a texture is at least 1 x 1 pixels, got {width} x {height}")
    limit = 4 * width * height if allocating else max(width, 4 * height)
    if limit > sys.maxsize:
        raise ValueError(f"a {width} x {height} texture is too large to address")
    return width, height


def _check_planes(planes) -> np.ndarray:
    if not isinstance(planes, np.ndarray) or planes.dtype != np.uint8 or planes.ndim != 2:
        raise TypeError("channel rows must be a 2-D uint8 array (rows, width)")
    return np.ascontiguousarray(planes)


def _events(buffer) -> np.ndarray:
    events = np.frombuffer(buffer, dtype=np.int64)
    events.setflags(write=False)
    return events


class Backend:
    """The codec's public operations on one set of kernels.

    :data:`native` runs the C extension, :data:`fallback` the Python
    reference; the module-level functions use the first available.
    """

    def __init__(self, name: str, kernels) -> None:
        self.name = name
        self._kernels = kernels

    def __repr__(self) -> str:
        return f"<avalint.format.codec.rle.Backend {self.name}>"

    def scan(self, data, width: int, height: int) -> TextureScan:
        width, height = _check_dims(width, height, allocating=False)
        chunk = _chunk_array(data)
        scanned = self._kernels.scan(chunk, width, height)
        row_offsets, overruns, noops, consumed, rows_complete, truncated_offset, produced, stream_exact = scanned
        truncated = truncated_offset is not None
        return TextureScan(
            width=width,
            height=height,
            size=len(chunk),
            row_offsets=_events(row_offsets),
            overruns=_events(overruns).reshape(-1, 3),
            noops=_events(noops),
            consumed=consumed,
            rows_complete=rows_complete,
            truncated_offset=truncated_offset,
            missing=4 * width * height - produced if truncated else 0,
            slack=0 if truncated else len(chunk) - consumed,
            stream_exact=bool(stream_exact),
        )

    def decode_rows(self, data, width: int, height: int) -> np.ndarray:
        width, height = _check_dims(width, height, allocating=True)
        chunk = _chunk_array(data)
        out = np.empty(4 * width * height, dtype=np.uint8)
        self._kernels.decode_rows(chunk, width, height, out)
        return out.reshape(4 * height, width)

    def decode_stream(self, data, width: int, height: int) -> np.ndarray | None:
        width, height = _check_dims(width, height, allocating=True)
        chunk = _chunk_array(data)
        if 4 * width * height > MAX_EXPANSION * len(chunk):
            return None  # R12: cannot be exact; allocate nothing
        out = np.empty(4 * width * height, dtype=np.uint8)
        if not self._kernels.decode_stream(chunk, width, height, out):
            return None
        return out.reshape(4 * height, width)

    def encode_rows(self, planes: np.ndarray) -> bytes:
        planes = _check_planes(planes)
        nrows, width = planes.shape
        return self._kernels.encode_rows(planes, width, nrows)

    def encoded_size(self, planes: np.ndarray) -> int:
        planes = _check_planes(planes)
        nrows, width = planes.shape
        return self._kernels.encoded_size(planes, width, nrows)


def _load_native() -> Backend | None:
    if os.environ.get("AVALINT_NO_NATIVE", "") not in ("", "0"):
        return None
    try:
        # By name: the extension has no stub, and a type checker that finds the built module
        # beside this file could not see its attributes either.
        kernels = importlib.import_module("avalint.format.codec._packbits")
    except ImportError:
        return None
    return Backend("c", kernels)


fallback: Backend = Backend("python", _PythonKernels)
native: Backend | None = _load_native()
NATIVE: bool = native is not None
_active: Backend = native or fallback


# --------------------------------------------------------------------------
# Public functions.


def scan(data, width: int, height: int) -> TextureScan:
    """Validate a texture chunk by the per-row reading, without decoding it.

    Memory is O(rows started + events), never 4·W·H: every started row but
    the last and every event consumes at least one byte of ``data``.
    ``stream_exact`` is computed only when there are overruns.
    Raises ValueError when width or height is below 1 (or too large to
    address); never on the content of ``data``.
    """
    return _active.scan(data, width, height)


def decode_rows(data, width: int, height: int) -> np.ndarray:
    """Decode by the per-row reading into uint8 (4·height, width).

    Overrunning packets are clipped at their row end, no-ops skipped, missing
    bytes (truncation) are zero, slack is ignored. This allocates 4·W·H bytes:
    callers bound the dimensions first (R12, ``max-texture-pixels``).
    """
    return _active.decode_rows(data, width, height)


def decode_stream(data, width: int, height: int) -> np.ndarray | None:
    """Decode by the continuous-stream reading into uint8 (4·height, width).

    None unless the stream yields exactly 4·W·H bytes and ends on the last
    byte of ``data``. Nothing is allocated when R12 rules that out.
    """
    return _active.decode_stream(data, width, height)


def encode_row(row) -> bytes:
    """The canonical (R14) encoding of one channel row; b"" for an empty row.

    ``row`` is bytes-like or a 1-D uint8 array.
    """
    row = _chunk_array(row)
    if len(row) == 0:
        return b""
    return _active.encode_rows(row.reshape(1, -1))


def encode_rows(planes: np.ndarray) -> bytes:
    """The canonical encodings of the rows of ``planes`` (uint8, (rows, width)),
    concatenated: no packet crosses a row."""
    return _active.encode_rows(planes)


def encoded_size(planes: np.ndarray) -> int:
    """``len(encode_rows(planes))``, computed without building the bytes."""
    return _active.encoded_size(planes)


def planes_to_pixels(planes: np.ndarray, width: int, height: int) -> np.ndarray:
    """Channel rows (4·H, W) in R10 order -> RGBA pixels (H, W, 4)."""
    if planes.shape != (4 * height, width):
        raise ValueError(
            f"a {width} x {height} texture has {4 * height} channel rows of "
            f"{width} bytes, got an array of shape {planes.shape}"
        )
    # One strided copy per channel: about twice as fast as numpy's generic
    # transposed copy, whose innermost axis would be the 4 channels.
    rows = planes.reshape(height, 4, width)
    pixels = np.empty((height, width, 4), planes.dtype)
    for channel in range(4):
        pixels[:, :, channel] = rows[:, channel, :]
    return pixels


def pixels_to_planes(pixels: np.ndarray) -> np.ndarray:
    """RGBA pixels (H, W, 4) -> channel rows (4·H, W) in R10 order, C-contiguous."""
    if pixels.ndim != 3 or pixels.shape[2] != len(CHANNELS):
        raise ValueError(f"pixels must have shape (height, width, 4), got {pixels.shape}")
    height, width, _ = pixels.shape
    planes = np.empty((height, 4, width), pixels.dtype)
    for channel in range(4):
        planes[:, channel, :] = pixels[:, :, channel]
    return planes.reshape(4 * height, width)

"""The search for the true value of a corrupted count (SPEC §9, R16).

A count field the decoder stopped at (AVA104 on the vertex count, the patch
count, a texture size or a bone vertex count) in a file that still ends on its
header id is searched for. Candidate values come from the structure that must
follow the count, and go through three sieves, cheapest first: numpy filters
over every candidate at once (corners in range, a bone record that fits and
closes the tree), then a walk of the records that must follow (each patch
record read once for all the candidates that fall into step with it; at first
at most ``WALK_BUDGET`` new records a candidate, then what is left of
``MAX_WALKED`` records in all), then a full decode of at most ``MAX_DECODED``.

A candidate works when the file then decodes completely, with every index in
range, the end id equal to the header id and nothing after it. One working
candidate is taken. When several work, each one's model is checked by the
engine with the default rules (every severity; group 6, the budgets, left
out), and the one with the fewest findings is taken when it alone has that
number (R16). Otherwise (none works, the fewest findings are shared, or the
bounds left candidates undecided) no value is taken, and the file is treated
as cut at the count.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from avalint.analysis.engine import Settings, run_rules
from avalint.analysis.registry import decode_failures, decode_stops
from avalint.analysis.rule import Context, Options
from avalint.format.codec import layout as L
from avalint.format.codec.decode import loads
from avalint.format.model import Anomaly, Model
from avalint.repair.salvage_fields import (
    i32,
    index_of,
    known,
    layout_of,
    offset_of,
    pending_after,
    with_i32,
)
from avalint.repair.salvage_report import Candidate, Search

MAX_DECODED = 64  # §9: at most 64 candidates decoded in all
WALK_BUDGET = 128  # new patch records one candidate's first walk may read
MAX_WALKED = 1 << 17  # records all cheap walks of one file read together
_BLOCK = 1 << 18  # candidates filtered by one numpy pass (its arrays stay a few MB)
_NUL_WINDOW = 1 << 16  # bytes scanned at once for bone-name terminators
_BONE_LEVELS = 6  # bone records the numpy sieve reads after a candidate
_NO_INDEX = 2**31  # the lowest vertex index of a bone that lists none
_INDEX_PROBE = 64  # bone vertex indices checked before all of them are
_NAME_PROBE = 16  # bytes searched for a name's NUL at once, before a wider search
_PROBE = 64  # patch records read by the first numpy pass of a stretch; each full pass reads 4 times more
# Where a bone record's fields are (R12, R13): its flags from the record's start, its vertex count
# from the byte after its name's NUL.
_PROGENY_AT, _SIBLING_AT = L.BONE_FLAGS_OFFSETS["progeny"], L.BONE_FLAGS_OFFSETS["sibling"]
_COUNT_AT = L.BONE_TRANSFORM_OFFSETS["count"]

# -- cheap rejection ------------------------------------------------------------------


class _Structure:
    """Questions about what could follow a position: the sieves of the count search (§9)."""

    def __init__(self, data: bytes, vertex_limit: int) -> None:
        self.data = data
        self.vertex_limit = vertex_limit  # more vertices than any candidate has: bone indices must be below
        self.size = len(data)
        self.u8 = np.frombuffer(data, np.uint8)
        self.walked = 0
        self.chains: dict[int, _Chain] = {}
        self._records: dict[int, _Records] = {}

    def i32_at(self, positions: np.ndarray) -> np.ndarray:
        """The i32 at each byte position (each with 4 bytes after it)."""
        u8 = self.u8
        value = u8[positions].astype(np.uint32)
        for shift in (1, 2, 3):
            value |= u8[positions + shift].astype(np.uint32) << np.uint32(8 * shift)
        return value.view(np.int32)

    def corners_fit(self, positions: np.ndarray, vertex_count: int | np.ndarray) -> np.ndarray:
        """A patch record fits at each position and its four corners index existing vertices."""
        ok = positions + L.PATCH_SIZE <= self.size
        inside = np.flatnonzero(ok)
        at = positions[inside]
        limit = vertex_count[inside] if isinstance(vertex_count, np.ndarray) else vertex_count
        good = np.ones(len(at), bool)
        for corner in range(4):
            value = self.i32_at(at + 4 * corner)
            good &= (value >= 0) & (value < limit)
        ok[inside] = good
        return ok

    def next_nul(self, starts: np.ndarray) -> np.ndarray:
        """The position of the first NUL at or after each start, or -1."""
        found = np.full(len(starts), -1, np.int64)
        near = np.flatnonzero(starts + _NAME_PROBE <= self.size)
        window = self.u8[starts[near, None] + np.arange(_NAME_PROBE)] == 0
        hit = window.any(axis=1)
        found[near[hit]] = starts[near[hit]] + window[hit].argmax(axis=1)
        far = np.flatnonzero(found < 0)
        found[far] = self._next_nul_far(starts[far])
        return found

    def _next_nul_far(self, starts: np.ndarray) -> np.ndarray:
        """``next_nul`` by windows of the file, for starts with no NUL close by."""
        order = np.argsort(starts, kind="stable")
        sorted_starts = starts[order]
        found = np.full(len(starts), -1, np.int64)
        i = 0
        while i < len(sorted_starts):
            low = int(sorted_starts[i])
            if low >= self.size:
                break
            high = min(low + _NUL_WINDOW, self.size)
            j = max(int(np.searchsorted(sorted_starts, high, "left")), i + 1)
            nuls = np.flatnonzero(self.u8[low:high] == 0) + low
            k = np.searchsorted(nuls, sorted_starts[i:j])
            beyond = self.data.find(b"\0", high)
            found[i:j] = np.where(k < len(nuls), nuls[np.minimum(k, len(nuls) - 1)], beyond) if len(nuls) else beyond
            i = j
        out = np.empty_like(found)
        out[order] = found
        return out

    def bones_fit(self, positions: np.ndarray, pending: np.ndarray, levels: int = _BONE_LEVELS) -> np.ndarray:
        """A bone record fits at each position, and then either the tree closes on the end id or (up to
        ``levels`` records deep) another bone record fits."""
        ok = np.zeros(len(positions), bool)
        inside = np.flatnonzero(positions + L.BONE_MIN_SIZE + L.END_ID_SIZE <= self.size)
        at = positions[inside]
        name_end = self.next_nul(at + L.BONE_FLAGS_SIZE)
        good = (name_end >= 0) & (name_end + 1 + L.BONE_TRANSFORM_SIZE + L.END_ID_SIZE <= self.size)
        inside, at, name_end = inside[good], at[good], name_end[good]
        count = self.i32_at(name_end + 1 + _COUNT_AT).astype(np.int64)
        end = name_end + 1 + L.BONE_TRANSFORM_SIZE + 4 * count
        good = (count >= 0) & (end + L.END_ID_SIZE <= self.size)
        inside, at, end = inside[good], at[good], end[good]
        left = pending[inside] - 1 + (self.i32_at(at + _PROGENY_AT) != 0) + (self.i32_at(at + _SIBLING_AT) != 0)
        room = (self.size - L.END_ID_SIZE - end) // L.BONE_MIN_SIZE
        fits = left <= room  # no more subtrees promised than bone records could fit
        inside, end, left = inside[fits], end[fits], left[fits]
        closed = left == 0
        ok[inside[closed]] = end[closed] == self.size - L.END_ID_SIZE
        more = np.flatnonzero(~closed)
        ok[inside[more]] = self.bones_fit(end[more], left[more], levels - 1) if levels > 1 else True
        return ok

    def tail_fits(self, positions: np.ndarray) -> np.ndarray:
        """The reserved field at each position, then no bones (exactly the end id left) or a bone tree."""
        bones = positions + L.RESERVED_SIZE
        empty = bones == self.size - L.END_ID_SIZE
        return empty | self.bones_fit(bones, np.ones(len(bones), np.int64))

    # -- the walk: the records that must follow, read as the decoder reads them --------
    def walk(self, start: _Start, reserved: bool, pending: int | None, budget: int) -> bool | None:
        """Read what must follow a candidate: its patch records, the reserved field if ``reserved``,
        then a whole bone tree (``pending`` None) or ``pending`` more subtrees, then the end id at the
        end of the file. False when that cannot be, True when it is exactly so, None when the bound
        was reached first (the decoder decides). ``budget``: patch records this walk may read anew."""
        pos = self.records(start.vertex_count).land(start.position, start.patches, budget)
        if pos is None or pos < 0:
            return None if pos is None else False
        size = self.size
        if reserved:
            pos += L.RESERVED_SIZE
            if size - pos <= L.END_ID_SIZE:  # R13: an empty tree leaves exactly the end id
                return size - pos == L.END_ID_SIZE
            pending = 1
        if not pending:
            return pos == size - L.END_ID_SIZE
        chain = self.chain(pos)
        if chain is None:
            return None
        # R13: the tree closes on the first record that leaves no subtree pending; that must be the last.
        return (
            chain.reaches
            and pending + chain.total == 0
            and pending + chain.lowest > 0
            and chain.low >= 0
            and chain.high < start.vertex_count
        )

    def records(self, vertex_count: int) -> _Records:
        """The patch records read so far for candidates with ``vertex_count`` vertices."""
        if vertex_count not in self._records:
            self._records[vertex_count] = _Records(self, vertex_count)
        return self._records[vertex_count]

    def stretch(self, pos: int, most: int, vertex_count: int) -> np.ndarray:
        """The ends of up to ``most`` untextured patch records read one after the other from ``pos``,
        whose corners index existing vertices: fewer when the file ends, or the next record is textured
        or has a corner out of range."""
        fit = max(0, min((self.size - pos) // L.PATCH_SIZE, most))
        view = np.frombuffer(self.data, L.PATCH_DTYPE, fit, pos)
        corners = view["corners"]
        bad = (corners < 0).any(axis=1) | (corners >= vertex_count).any(axis=1)
        stop = np.flatnonzero(bad | (view["width"] != 0) | (view["height"] != 0))
        run = int(stop[0]) if len(stop) else fit
        return pos + L.PATCH_SIZE * np.arange(1, run + 1, dtype=np.int64)

    def untextured(self, pos: int) -> bool:
        """R8: a whole patch record at ``pos`` says (width, height) = (0, 0): it has no texture chunk."""
        return pos + L.PATCH_SIZE <= self.size and not any(
            struct.unpack_from("<ii", self.data, pos + L.PATCH_FIELD_OFFSETS["width"])
        )

    def next_record(self, pos: int, vertex_count: int) -> int:
        """R8: where the patch record at ``pos`` ends, texture chunk included, or -1 when no record whose
        corners index existing vertices can stand there."""
        data, size = self.data, self.size
        if pos + L.PATCH_SIZE > size:
            return -1
        corners = struct.unpack_from("<4i", data, pos)
        if min(corners) < 0 or max(corners) >= vertex_count:
            return -1
        width, height = struct.unpack_from("<ii", data, pos + L.PATCH_FIELD_OFFSETS["width"])
        pos += L.PATCH_SIZE
        if (width, height) == (0, 0):
            return pos
        chunk = i32(data, pos) if pos + L.TEXTURE_SIZE_FIELD <= size else -1
        if chunk < 0 or pos + L.TEXTURE_SIZE_FIELD + chunk > size:
            return -1
        return pos + L.TEXTURE_SIZE_FIELD + chunk

    def _bone(self, pos: int) -> tuple[int, int, int, int] | None:
        """(flags - 1, end, lowest, highest vertex index) of the bone record at ``pos``, or None."""
        data, size = self.data, self.size
        name_end = data.find(b"\0", pos + L.BONE_FLAGS_SIZE) if pos + L.BONE_FLAGS_SIZE < size else -1
        if name_end < 0 or name_end + 1 + L.BONE_TRANSFORM_SIZE > size:
            return None
        count = i32(data, name_end + 1 + _COUNT_AT)
        end = name_end + 1 + L.BONE_TRANSFORM_SIZE + 4 * count
        if count < 0 or end + L.END_ID_SIZE > size:
            return None
        indices = np.frombuffer(data, "<i4", count, end - 4 * count)
        head = indices[:_INDEX_PROBE]  # a list of garbage fails in its first indices, before a full pass
        if count and (head.min() < 0 or head.max() >= self.vertex_limit):
            return None
        low, high = (int(indices.min()), int(indices.max())) if count else (_NO_INDEX, -1)
        return (i32(data, pos + _PROGENY_AT) != 0) + (i32(data, pos + _SIBLING_AT) != 0) - 1, end, low, high

    def chain(self, pos: int) -> _Chain | None:
        """What the bone records read from ``pos`` on add up to, whatever is pending (None past the bound).

        The record after a bone does not depend on how many subtrees are
        pending, so the chain from a position is read once for all candidates
        that reach it (they often do: a wrong start falls into step with the
        true records).
        """
        path: list[tuple[int, int, int, int]] = []
        memo, end_id = self.chains, self.size - L.END_ID_SIZE
        while pos not in memo and pos != end_id:
            if self.walked >= MAX_WALKED:
                return None
            self.walked += 1
            bone = self._bone(pos)
            if bone is None:
                memo[pos] = _BROKEN
                break
            path.append((pos, *bone[:1], *bone[2:]))
            pos = bone[1]
        after = memo.get(pos, _EMPTY)
        for start, delta, low, high in reversed(path):
            after = memo[start] = after.after(delta, low, high)
        return after


@dataclass(frozen=True)
class _Chain:
    """Bone records read one after the other up to the end id: whether they reach it exactly, the sum of
    (flags - 1) over them, its lowest value over every proper prefix, and their vertex index range."""

    reaches: bool
    total: int = 0
    lowest: float = float("inf")
    low: int = _NO_INDEX
    high: int = -1

    def after(self, delta: int, low: int, high: int) -> _Chain:
        """The chain of one more record before these."""
        if not self.reaches:
            return self
        lowest = float("inf") if self is _EMPTY else min(delta, delta + self.lowest)
        return _Chain(True, delta + self.total, lowest, min(low, self.low), max(high, self.high))


_EMPTY = _Chain(True)
_BROKEN = _Chain(False)


@dataclass(eq=False)
class _Run:
    """Positions reached by reading patch records one after the other from ``positions[0]``.

    Past its last position a run goes on in ``link`` (the run and index the
    next record leads to), or ends there (``ended``: no record can be read at
    its last position), or is still ``open`` (not read further yet).
    """

    positions: list[int]
    link: tuple[_Run, int] | None = None
    ended: bool = False

    @property
    def open(self) -> bool:
        return self.link is None and not self.ended


class _Records:
    """Patch records read from any position at most once, for every candidate of one vertex count.

    A wrong candidate often falls into step with the true records (it starts at
    a later record of the file): it then reads the positions an earlier
    candidate read, and lands ``count`` records on in one lookup instead of a
    walk of its own.
    """

    def __init__(self, structure: _Structure, vertex_count: int) -> None:
        self.structure = structure
        self.vertex_count = vertex_count
        self.at: dict[int, tuple[_Run, int]] = {}

    def land(self, pos: int, count: int, budget: int) -> int | None:
        """The position after ``count`` records from ``pos``; -1 when they cannot all be read; None when
        ``budget`` new records (or the bound of all walks) were read first."""
        if pos not in self.at:
            self.at[pos] = (_Run([pos]), 0)
        run, target = self.at[pos]
        target += count
        s = self.structure
        while target >= len(run.positions):
            if run.ended:
                return -1
            if s.walked >= MAX_WALKED or (run.open and budget <= 0):
                return None
            if run.link is not None:
                s.walked += 1  # a hop counts as a record read: the bound holds however runs link
                target += run.link[1] - len(run.positions)
                run = run.link[0]
            else:
                budget -= self._extend(run, min(target + 1 - len(run.positions), budget))
        return run.positions[target]

    def _extend(self, run: _Run, most: int) -> int:
        """Read up to ``most`` records past the end of an open run: how many were read."""
        s, read, probe = self.structure, 0, _PROBE
        while read < most and s.walked < MAX_WALKED:
            pos, wanted = run.positions[-1], min(most - read, MAX_WALKED - s.walked, probe)
            if wanted < _PROBE or not s.untextured(pos):  # a few records, or a textured one: one by one
                ends = [s.next_record(pos, self.vertex_count)]
            else:
                ends = s.stretch(pos, wanted, self.vertex_count).tolist()
                if len(ends) == wanted:
                    probe *= 4  # geometric probes: long untextured stretches cost few numpy passes
                else:  # the record the stretch stopped at: textured, or not a record at all
                    ends.append(s.next_record(ends[-1] if ends else pos, self.vertex_count))
            for end in ends:
                read += 1
                s.walked += 1
                if end < 0:
                    run.ended = True
                elif end in self.at:
                    run.link = self.at[end]
                else:
                    self.at[end] = (run, len(run.positions))
                    run.positions.append(end)
                    continue
                return read
        return read


@dataclass(frozen=True)
class _Start:
    """Where a candidate's walk starts: ``patches`` patch records at ``position``, ``vertex_count`` vertices."""

    value: int
    position: int
    patches: int
    vertex_count: int


# -- the count search -----------------------------------------------------------------


_Ints = np.ndarray | list[int]  # candidate values, or where their walks start, in the order they were found


@dataclass
class _Candidates:
    """Candidate values of one count that passed the numpy sieve, with where their walk starts."""

    values: list[np.ndarray] = field(default_factory=list)
    starts: list[np.ndarray] = field(default_factory=list)
    patches: list[np.ndarray] = field(default_factory=list)
    vertex_counts: list[np.ndarray] = field(default_factory=list)
    considered: int = 0
    reserved: bool = True  # the walk reads the reserved field and a whole bone tree
    pending: int | None = None  # or, without it, this many bone subtrees

    def add(self, values: _Ints, starts: _Ints, patches: _Ints | int, vertex_counts: _Ints | int) -> None:
        self.values.append(np.asarray(values, np.int64))
        self.starts.append(np.asarray(starts, np.int64))
        self.patches.append(np.broadcast_to(np.asarray(patches, np.int64), np.shape(values)))
        self.vertex_counts.append(np.broadcast_to(np.asarray(vertex_counts, np.int64), np.shape(values)))

    def rows(self) -> Iterator[_Start]:
        for values, starts, patches, counts in zip(
            self.values, self.starts, self.patches, self.vertex_counts, strict=True
        ):
            for row in zip(values.tolist(), starts.tolist(), patches.tolist(), counts.tolist(), strict=True):
                yield _Start(*row)


def _vertex_candidates(s: _Structure, count_offset: int) -> _Candidates:
    """n vertices put the patch count at 13 + 12n; m patches follow, or the tail when m = 0."""
    found = _Candidates()
    first = count_offset + L.COUNT_SIZE
    total = max(0, (s.size - first - L.COUNT_SIZE - L.RESERVED_SIZE - L.END_ID_SIZE) // L.VERTEX_SIZE + 1)
    found.considered = total
    for low in range(0, total, _BLOCK):
        n = np.arange(low, min(low + _BLOCK, total), dtype=np.int64)
        at = first + L.VERTEX_SIZE * n
        m = s.i32_at(at).astype(np.int64)
        ok = (m >= 0) & (at + 4 + L.PATCH_SIZE * m + L.RESERVED_SIZE + L.END_ID_SIZE <= s.size)
        some = ok & (m > 0)
        some[some] = s.corners_fit(at[some] + 4, n[some])
        none = ok & (m == 0)
        none[none] = s.tail_fits(at[none] + 4)
        keep = some | none
        found.add(n[keep], at[keep] + 4, m[keep], n[keep])
    return found


def _run_ends(s: _Structure, start: int, vertex_count: int) -> np.ndarray:
    """The ends of consecutive patch records from ``start`` whose corners index existing vertices
    (``start`` itself first): where a count of 0, 1, 2 … records would leave the reserved field."""
    ends = [np.array([start], np.int64)]
    pos, probe = start, _PROBE
    while pos + L.PATCH_SIZE <= s.size:
        wanted = min((s.size - pos) // L.PATCH_SIZE, probe)
        stretch = s.stretch(pos, wanted, vertex_count)
        ends.append(stretch)
        pos = int(stretch[-1]) if len(stretch) else pos
        if len(stretch) == wanted:
            probe *= 4
            continue
        pos = s.next_record(pos, vertex_count)  # textured, or not a record at all
        if pos < 0:
            break
        ends.append(np.array([pos], np.int64))
        probe = _PROBE
    return np.concatenate(ends)


def _patch_candidates(s: _Structure, count_offset: int, vertex_count: int) -> _Candidates:
    found = _Candidates()
    ends = _run_ends(s, count_offset + L.COUNT_SIZE, vertex_count)
    found.considered = len(ends)
    keep = np.flatnonzero(s.tail_fits(ends))
    found.add(keep, ends[keep], 0, vertex_count)
    return found


def _offset_candidates(s: _Structure, first: int, last: int, patches: int, vertex_count: int) -> np.ndarray:
    """Offsets k in [0, last - first] where the rest can follow at first + k: patch records, or the tail."""
    kept = []
    for low in range(first, last + 1, _BLOCK):
        at = np.arange(low, min(low + _BLOCK, last + 1), dtype=np.int64)
        ok = s.corners_fit(at, vertex_count) if patches else s.tail_fits(at)
        kept.append(at[ok] - first)
    return np.concatenate(kept) if kept else np.zeros(0, np.int64)


def _texture_candidates(s: _Structure, model: Model, size_offset: int, index: int) -> _Candidates:
    found = _Candidates()
    declared = i32(s.data, known(layout_of(model).patch_count_offset))
    after = declared - index - 1
    first = size_offset + L.TEXTURE_SIZE_FIELD
    last = s.size - L.PATCH_SIZE * after - L.RESERVED_SIZE - L.END_ID_SIZE
    vertex_count = len(model.vertices)
    if last >= first:
        found.considered = last - first + 1
        k = _offset_candidates(s, first, last, after, vertex_count)
        found.add(k, first + k, after, vertex_count)
    return found


def _bone_candidates(s: _Structure, model: Model, count_offset: int, index: int) -> _Candidates:
    pending = pending_after(model, index + 1)
    found = _Candidates(reserved=False, pending=pending)
    first = count_offset + L.COUNT_SIZE
    vertex_count = len(model.vertices)
    room = max(0, (s.size - L.END_ID_SIZE - first) // 4)
    indices = np.frombuffer(s.data, "<i4", room, first)
    bad = np.flatnonzero((indices < 0) | (indices >= vertex_count))
    most = int(bad[0]) if len(bad) else room  # every listed index must be in range
    found.considered = most + 1
    if pending == 0:  # the tree closes after this bone: the list runs up to the end id
        whole = (s.size - L.END_ID_SIZE - first) // 4
        if whole <= most and first + 4 * whole == s.size - L.END_ID_SIZE:
            found.add([whole], [first + 4 * whole], 0, vertex_count)
        return found
    for low in range(0, most + 1, _BLOCK):
        k = np.arange(low, min(low + _BLOCK, most + 1), dtype=np.int64)
        at = first + 4 * k
        ok = s.bones_fit(at, np.full(len(at), pending, np.int64))
        found.add(k[ok], at[ok], 0, vertex_count)
    return found


def _works(candidate: Model, header_faults: set[str]) -> bool:
    """§9: decodes completely, every index in range, the end id the header id, nothing after it."""
    codes = {a.code for a in candidate.decoder_anomalies}
    if codes & decode_stops() or (codes & decode_failures()) - header_faults:
        return False
    if candidate.trailing or candidate.effective_end_id != candidate.header_id:
        return False
    count = len(candidate.vertices)
    corners = candidate.patches.corners
    if len(corners) and (corners.min() < 0 or corners.max() >= count):
        return False
    return all(not len(b.vertices) or (b.vertices.min() >= 0 and b.vertices.max() < count) for b in candidate.bones)


def _candidates(s: _Structure, model: Model, stop: Anomaly) -> _Candidates:
    """The values of the count at ``stop`` that pass the numpy sieve, by the field it is."""
    pointer, offset = stop.pointer, offset_of(stop)
    if pointer == "/vertices":
        return _vertex_candidates(s, offset)
    if pointer == "/patches":
        return _patch_candidates(s, offset, len(model.vertices))
    if pointer.endswith("/texture/size"):
        return _texture_candidates(s, model, offset, index_of(pointer))
    return _bone_candidates(s, model, offset, index_of(pointer))


def _sieve(s: _Structure, found: _Candidates) -> tuple[list[_Start], str | None]:
    """The candidates whose walk does not rule them out, those the walk confirms first; and why the
    sieve stopped before the last candidate, if it did.

    Each walk first reads at most ``WALK_BUDGET`` patch records anew, so no candidate spends the
    bound of all walks alone; the candidates left undecided then walk again in order, sharing what
    is left of the bound (the first of them usually reads the true records to their end, and the
    others, in step with them, are then decided by a lookup).
    """
    sure: list[_Start] = []
    unsure: list[_Start] = []
    verdict = None
    for start in found.rows():
        if s.walked >= MAX_WALKED:
            verdict = f"the walks reached their bound of {MAX_WALKED} records before the candidates ran out"
            break
        result = s.walk(start, found.reserved, found.pending, WALK_BUDGET)
        if result is not False:
            (sure if result else unsure).append(start)
        if len(sure) > MAX_DECODED:
            verdict = f"more than {MAX_DECODED} candidates survive the cheap checks"
            break
    undecided: list[_Start] = []
    for start in unsure:
        result = s.walk(start, found.reserved, found.pending, MAX_WALKED)
        if result is not False:
            (sure if result else undecided).append(start)
    if verdict is None and len(sure) + len(undecided) > MAX_DECODED:
        verdict = f"more than {MAX_DECODED} candidates survive the cheap checks"
    return sure + undecided, verdict


# -- the choice between working candidates (R16) ----------------------------------------------

_BUDGETS = "AVA6"  # SPEC §2 group 6: the budgets a project sets, left out of a candidate's check


@lru_cache(maxsize=4)
def _judging(max_pixels: int) -> Settings:
    """The settings a working candidate is checked with (R16): the default rules but group 6, every
    severity counted, the default options (with the texture bound the file is decoded with)."""
    default = Settings.default()
    selected = frozenset(code for code in default.selected if not code.startswith(_BUDGETS))
    return Settings(selected, options=Options(max_texture_pixels=max_pixels))


def findings_of(model: Model, max_pixels: int, most: int | None = None) -> int:
    """R16: the number of findings the engine reports for a candidate's model; with ``most``, counted
    no further than ``most + 1``."""
    settings = _judging(max_pixels)
    found = run_rules(Context(model, settings.options), settings.selected, most)
    return sum(len(problems) for problems in found.values())


class _Readings:
    """The working candidates as they are decoded: each with its findings once a second one works (a lone
    working candidate is not checked), and the model of the first with the fewest (the one R16 may take;
    with the candidate being decoded, at most two models are held).

    The first is counted in full, each later one only until it has more findings than the fewest so
    far (it cannot be taken then; ``settle`` counts it in full if the file is cut at the count).
    """

    def __init__(self, max_pixels: int) -> None:
        self.max_pixels = max_pixels
        self.working: list[Candidate] = []
        self.best: Model | None = None
        self.fewest: int | None = None

    def add(self, value: int, model: Model) -> None:
        if not self.working:
            self.working.append(Candidate(value))
            self.best = model
            return
        if self.fewest is None:
            assert self.best is not None  # the first working model, kept until a second one works
            self.fewest = findings_of(self.best, self.max_pixels)
            self.working[0] = Candidate(self.working[0].value, self.fewest)
        count = findings_of(model, self.max_pixels, self.fewest)
        self.working.append(Candidate(value, count, at_least=count > self.fewest))
        if count < self.fewest:
            self.fewest, self.best = count, model

    def chosen(self, sieved: str | None) -> int | None:
        """R16: the one value that works, or the one with the fewest findings when it alone has that
        number; None when there is none, or the bounds left candidates undecided."""
        working = self.working
        if sieved is not None or not working:
            return None
        best = [c.value for c in working if c.findings == self.fewest and not c.at_least]
        return working[0].value if len(working) == 1 else (best[0] if len(best) == 1 else None)

    def settle(self, data: bytes, offset: int) -> None:
        """Count in full the readings whose count stopped at a bound (decoded again, one at a time)."""
        for index, candidate in enumerate(self.working):
            if candidate.at_least:
                model = loads(with_i32(data, offset, candidate.value), max_texture_pixels=self.max_pixels)
                self.working[index] = Candidate(candidate.value, findings_of(model, self.max_pixels))


def _decode_survivors(
    data: bytes, model: Model, stop: Anomaly, survivors: list[_Start], sieved: str | None, max_pixels: int
) -> tuple[_Readings, int]:
    """Decode the survivors (§9: at most ``MAX_DECODED``): the readings that work, and how many were decoded.

    When the sieve could not rule out all but ``MAX_DECODED``, no value can be shown to be the only
    one; the first survivors are still decoded until two work, to tell an ambiguous count from one
    the bounds left undecided.
    """
    faults = {a.code for a in model.decoder_anomalies} & (decode_failures() - decode_stops())  # the header's
    offset = offset_of(stop)
    readings = _Readings(max_pixels)
    decoded = 0
    for start in survivors[:MAX_DECODED]:
        if sieved is not None and len(readings.working) == 2:
            break
        decoded += 1
        candidate = loads(with_i32(data, offset, start.value), max_texture_pixels=max_pixels)
        if _works(candidate, faults):
            readings.add(start.value, candidate)
        del candidate
    return readings, decoded


def _verdict(working: list[Candidate], value: int | None, decoded: int, sieved: str | None) -> str:
    """The verdict on the working candidates, ``value`` the one taken (R16)."""
    listed = ", ".join(candidate.text() for candidate in working[:8]) + (", …" if len(working) > 8 else "")
    if sieved is not None:
        shown = f" ({listed}): ambiguous" if len(working) > 1 else ""
        return f"{sieved}; {len(working)} of the {decoded} decoded work{shown}"
    if len(working) <= 1:
        return "exactly one candidate works" if working else "no candidate works"
    if value is not None:
        return f"{len(working)} candidates work ({listed}); {value} alone has the fewest findings"
    fewest = min(candidate.findings or 0 for candidate in working)
    tied = ", ".join(str(c.value) for c in working if c.findings == fewest)
    return f"{len(working)} candidates work ({listed}); the fewest findings ({fewest}) are shared by {tied}: ambiguous"


def search_count(
    data: bytes, model: Model, stop: Anomaly, max_pixels: int
) -> tuple[int | None, Search, Model | None]:
    """The value of the count at ``stop`` that the structure (and R16) singles out, if there is one, the
    search that found it, and the model ``data`` decodes to with that value (None with no value)."""
    pointer = stop.pointer
    s = _Structure(data, len(data) // L.VERTEX_SIZE + 1 if pointer == "/vertices" else len(model.vertices))
    found = _candidates(s, model, stop)
    survivors, sieved = _sieve(s, found)
    if sieved is None:  # every survivor is decoded: in order of value (the true count is often the lowest,
        survivors.sort(key=lambda start: start.value)  # and the first reading that works is counted in full)
    readings, decoded = _decode_survivors(data, model, stop, survivors, sieved, max_pixels)
    value = readings.chosen(sieved)
    if value is None:
        readings.settle(data, offset_of(stop))  # R16: a file cut at the count lists each reading's findings
    working = readings.working
    verdict = _verdict(working, value, decoded, sieved)
    search = Search(pointer, found.considered, s.walked, decoded, len(working), verdict, tuple(working))
    return value, search, None if value is None else readings.best

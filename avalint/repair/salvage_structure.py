"""The cheap sieves of the count search (SPEC §9): what could follow a position in a damaged file.

``Structure`` answers, for many candidate positions at once (numpy), whether a
patch record or a bone record fits there, and walks the records that must
follow one candidate as the decoder would read them: each patch record read
once for every candidate that falls into step with it (``_Records``), each bone
chain once for every candidate that reaches it (``_Chain``), all walks of one
file bounded by ``MAX_WALKED`` records together.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from avalint.format.codec import layout as L
from avalint.repair.salvage_fields import i32

WALK_BUDGET = 128  # new patch records one candidate's first walk may read
MAX_WALKED = 1 << 17  # records all cheap walks of one file read together
BLOCK = 1 << 18  # candidates filtered by one numpy pass (its arrays stay a few MB)
_NUL_WINDOW = 1 << 16  # bytes scanned at once for bone-name terminators
_BONE_LEVELS = 6  # bone records the numpy sieve reads after a candidate
_NO_INDEX = 2**31  # the lowest vertex index of a bone that lists none
_INDEX_PROBE = 64  # bone vertex indices checked before all of them are
_NAME_PROBE = 16  # bytes searched for a name's NUL at once, before a wider search
PROBE = 64  # patch records read by the first numpy pass of a stretch; each full pass reads 4 times more
# Where a bone record's fields are (R12, R13): its flags from the record's start, its vertex count
# from the byte after its name's NUL.
_PROGENY_AT, _SIBLING_AT = L.BONE_FLAGS_OFFSETS["progeny"], L.BONE_FLAGS_OFFSETS["sibling"]
_COUNT_AT = L.BONE_TRANSFORM_OFFSETS["count"]

# -- cheap rejection ------------------------------------------------------------------


class Structure:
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
    def walk(self, start: Start, reserved: bool, pending: int | None, budget: int) -> bool | None:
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

    def __init__(self, structure: Structure, vertex_count: int) -> None:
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
        s, read, probe = self.structure, 0, PROBE
        while read < most and s.walked < MAX_WALKED:
            pos, wanted = run.positions[-1], min(most - read, MAX_WALKED - s.walked, probe)
            if wanted < PROBE or not s.untextured(pos):  # a few records, or a textured one: one by one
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
class Start:
    """Where a candidate's walk starts: ``patches`` patch records at ``position``, ``vertex_count`` vertices."""

    value: int
    position: int
    patches: int
    vertex_count: int

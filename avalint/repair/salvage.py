"""Salvage: rebuild a well-formed file from a damaged one (SPEC §9).

A salvage case is a file that ``fix`` refuses (AVA101–AVA104). The decoder
says where it stopped and why; salvage works on the bytes from there:

- **A corrupted count** (AVA104 on the vertex count, the patch count, a texture
  size or a bone vertex count) is tried first when the file still ends on its
  header id. Candidate values come from the structure that must follow the
  count, and go through three sieves, cheapest first: numpy filters over every
  candidate at once (corners in range, a bone record that fits and closes the
  tree), then a walk of the records that must follow (each patch record read
  once for all the candidates that fall into step with it; at first at most
  ``WALK_BUDGET`` new records a candidate, then what is left of ``MAX_WALKED``
  records in all), then a full decode of at most ``MAX_DECODED``. Exactly one
  candidate that decodes completely, with every index in range, the end id
  equal to the header id and nothing after it, is taken; otherwise the file is
  treated as cut at the count.
- **Cut files** keep every record that is complete (and whose corners index
  kept vertices), byte for byte, drop the partial record and what follows,
  close the bone tree, and write the reserved field (zeros if it was lost) and
  an end id equal to the header id.
- **Magic and version** are written as ``B`` and 1.

``salvage_bytes`` returns the new bytes (None when nothing can be kept) and a
``SalvageReport`` of what was decoded, kept and dropped. Its output is
verified before it is returned: it decodes fully and every kept record is the
input's, byte for byte (``VerificationError`` otherwise).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from avalint.analysis.registry import decode_failures, decode_stops
from avalint.core.errors import VerificationError
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.model import Anomaly, Bone, Layout, Model

if TYPE_CHECKING:
    from avalint.analysis.engine import Settings
    from avalint.repair.fixer import FixResult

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

# -- the report -------------------------------------------------------------------


@dataclass(frozen=True)
class Counts:
    """Records and bytes; ``None`` where the file does not say (a count that cannot be trusted)."""

    vertices: int | None = 0
    patches: int | None = 0
    textures: int | None = 0
    bones: int | None = 0
    bytes: int = 0

    def text(self) -> str:
        words = (("vertex", "vertices"), ("patch", "patches"), ("texture", "textures"), ("bone", "bones"),
                 ("byte", "bytes"))
        values = (self.vertices, self.patches, self.textures, self.bones, self.bytes)
        return ", ".join(
            f"{'?' if value is None else value} {one if value == 1 else many}"
            for value, (one, many) in zip(values, words, strict=False)
        )


@dataclass(frozen=True)
class Damage:
    """One decoder finding that makes the file a salvage case (AVA101–AVA104)."""

    code: str
    pointer: str
    offset: int | None
    message: str


@dataclass(frozen=True)
class Correction:
    """A count field rewritten: the value stored, the value the structure singles out, and why."""

    pointer: str
    offset: int
    stored: int
    corrected: int
    reason: str


@dataclass(frozen=True)
class Search:
    """The candidates tried for a corrupted count: how many were considered, walked, decoded and worked
    (``values``: those that work)."""

    pointer: str
    considered: int
    walked: int
    decoded: int
    working: int
    verdict: str
    values: tuple[int, ...] = ()


@dataclass(frozen=True)
class SalvageReport:
    """What salvage did to one file (SPEC §9); ``to_dict()`` gives plain data.

    ``outcome`` is ``restored`` (the file is whole again: a count corrected, or
    the magic and version rewritten), ``cut`` (complete records kept, the rest
    dropped) or ``nothing`` (the file is cut inside its header: nothing to keep).
    """

    outcome: str
    damage: tuple[Damage, ...]
    decoded: Counts
    kept: Counts
    dropped: Counts
    written: int
    correction: Correction | None = None
    search: Search | None = None
    rewritten: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def exit_status(self) -> int:
        """§9: 0 when the file was restored whole, 1 when records were dropped or nothing was kept."""
        return 0 if self.outcome == "restored" else 1

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def lines(self) -> list[str]:
        """The report as text, one fact a line."""
        out = [f"damage: {d.code} at {d.pointer or '/'}" + ("" if d.offset is None else f" (0x{d.offset:x})")
               + f": {d.message}" for d in self.damage]
        out.append(f"decoded: {self.decoded.text()}")
        if self.search is not None:
            s = self.search
            out.append(f"search for {s.pointer}: {s.considered} candidates considered, {s.walked} records walked, "
                       f"{s.decoded} decoded, {s.working} working: {s.verdict}")
        if self.correction is not None:
            c = self.correction
            out.append(f"corrected: {c.pointer} (0x{c.offset:x}) {c.stored} -> {c.corrected}: {c.reason}")
        out.append(f"kept: {self.kept.text()}")
        out.append(f"dropped: {self.dropped.text()}")
        out.extend(f"rewritten: {field_}" for field_ in self.rewritten)
        out.extend(f"note: {note}" for note in self.notes)
        out.append(f"outcome: {self.outcome}, {self.written} bytes written" if self.outcome != "nothing"
                   else "outcome: nothing could be kept; no file written")
        return out


# -- the plan of a cut file -----------------------------------------------------------


@dataclass
class _Plan:
    """The input spans a cut file keeps, and what is written anew around them."""

    header_id: bytes
    vertices_offset: int = L.HEADER_SIZE + L.COUNT_SIZE
    vertex_count: int = 0
    patches: list[tuple[int, int]] = field(default_factory=list)  # (start, end) of each kept record
    reserved: bytes | None = None
    bones: list[tuple[int, int]] = field(default_factory=list)
    flags: list[tuple[int, int]] = field(default_factory=list)  # flags written for each kept bone

    def encode(self, data: bytes) -> bytes:
        out = [L.MAGIC, self.header_id, struct.pack("<ii", L.VERSION, self.vertex_count)]
        out.append(data[self.vertices_offset:self.vertices_offset + L.VERTEX_SIZE * self.vertex_count])
        out.append(struct.pack("<i", len(self.patches)))
        out.extend(data[start:end] for start, end in self.patches)
        out.append(self.reserved if self.reserved is not None else bytes(L.RESERVED_SIZE))
        for (start, end), flags in zip(self.bones, self.flags, strict=False):
            out.append(struct.pack("<ii", *flags))
            out.append(data[start + L.BONE_FLAGS_SIZE:end])
        out.append(self.header_id)
        return b"".join(out)


def _i32(data: bytes, offset: int) -> int:
    return int.from_bytes(data[offset:offset + 4], "little", signed=True)


def _index(pointer: str) -> int:
    return int(pointer.split("/")[2])


def _layout(model: Model) -> Layout:
    """The layout of a decoded model (salvage reads only what ``loads`` returns)."""
    if model.layout is None:
        raise ValueError("salvage reads decoded models only")
    return model.layout


def _known(offset: int | None) -> int:
    """A layout offset the decoder reached (it reads the fields in file order)."""
    if offset is None:
        raise ValueError("salvage asked for the offset of a field the decoder did not reach")
    return offset


def _stored_flags(bone: Bone) -> tuple[int, int]:
    """R13: the flags as the file stores them (a decoded bone keeps them)."""
    if bone.stored_flags is None:
        raise ValueError("salvage reads decoded bones only")
    return bone.stored_flags


def _stop(model: Model) -> Anomaly | None:
    stops = decode_stops()
    return next((a for a in reversed(model.decoder_anomalies) if a.code in stops), None)


def _record_ends(model: Model) -> list[tuple[int, int]]:
    """(start, end) of every patch record the decoder read, texture chunk included (R8)."""
    layout, textures = _layout(model), model.patches.textures
    spans = []
    for index, start in enumerate(layout.patch_offsets.tolist()):
        end = start + L.PATCH_SIZE
        if index in textures:
            end += L.TEXTURE_SIZE_FIELD + len(textures[index].chunk)
        spans.append((start, end))
    return spans


def _pending_after(model: Model, bones: int) -> int:
    """R13: subtrees still to read after the first ``bones`` records (1 before any)."""
    pending = 1
    for bone in model.bones[:bones]:
        progeny, sibling = _stored_flags(bone)
        pending += (progeny != 0) + (sibling != 0) - 1
    return pending


def _closing_flags(model: Model, kept: int) -> list[tuple[int, int]]:
    """The flags of the first ``kept`` bones once the tree is closed after them.

    A stored flag is kept while it says what the closed tree says (R13: any
    non-zero value is 1); a flag promising a record that was dropped becomes 0.
    """
    from avalint.format.encode import bone_flags

    bones = model.bones[:kept]
    return [
        (_closing_flag(progeny, has_child), _closing_flag(sibling, has_sibling))
        for (progeny, sibling), (has_child, has_sibling) in zip(
            map(_stored_flags, bones), bone_flags(bones), strict=True
        )
    ]


def _closing_flag(stored: int, wanted: bool) -> int:
    return stored if (stored != 0) == wanted else int(wanted)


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
        chunk = _i32(data, pos) if pos + L.TEXTURE_SIZE_FIELD <= size else -1
        if chunk < 0 or pos + L.TEXTURE_SIZE_FIELD + chunk > size:
            return -1
        return pos + L.TEXTURE_SIZE_FIELD + chunk

    def _bone(self, pos: int) -> tuple[int, int, int, int] | None:
        """(flags - 1, end, lowest, highest vertex index) of the bone record at ``pos``, or None."""
        data, size = self.data, self.size
        name_end = data.find(b"\0", pos + L.BONE_FLAGS_SIZE) if pos + L.BONE_FLAGS_SIZE < size else -1
        if name_end < 0 or name_end + 1 + L.BONE_TRANSFORM_SIZE > size:
            return None
        count = _i32(data, name_end + 1 + _COUNT_AT)
        end = name_end + 1 + L.BONE_TRANSFORM_SIZE + 4 * count
        if count < 0 or end + L.END_ID_SIZE > size:
            return None
        indices = np.frombuffer(data, "<i4", count, end - 4 * count)
        head = indices[:_INDEX_PROBE]  # a list of garbage fails in its first indices, before a full pass
        if count and (head.min() < 0 or head.max() >= self.vertex_limit):
            return None
        low, high = (int(indices.min()), int(indices.max())) if count else (_NO_INDEX, -1)
        return (_i32(data, pos + _PROGENY_AT) != 0) + (_i32(data, pos + _SIBLING_AT) != 0) - 1, end, low, high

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
    declared = _i32(s.data, _known(_layout(model).patch_count_offset))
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
    pending = _pending_after(model, index + 1)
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


def _with_i32(data: bytes, offset: int, value: int) -> bytes:
    out = bytearray(data)
    struct.pack_into("<i", out, offset, value)
    return bytes(out)


def _candidates(s: _Structure, model: Model, stop: Anomaly) -> _Candidates:
    """The values of the count at ``stop`` that pass the numpy sieve, by the field it is."""
    pointer, offset = stop.pointer, _offset(stop)
    if pointer == "/vertices":
        return _vertex_candidates(s, offset)
    if pointer == "/patches":
        return _patch_candidates(s, offset, len(model.vertices))
    if pointer.endswith("/texture/size"):
        return _texture_candidates(s, model, offset, _index(pointer))
    return _bone_candidates(s, model, offset, _index(pointer))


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


def _decide(data: bytes, model: Model, stop: Anomaly, survivors: list[_Start], sieved: str | None,
            max_pixels: int) -> tuple[list[int], int, str]:
    """Decode the survivors (§9: at most ``MAX_DECODED``): the values that work, how many were decoded,
    and the verdict.

    When the sieve could not rule out all but ``MAX_DECODED``, no value can be shown to be the only
    one; the first survivors are still decoded until two work, to tell an ambiguous count from one
    the bounds left undecided.
    """
    header_faults = {a.code for a in model.decoder_anomalies} & {"AVA101", "AVA102"}
    working: list[int] = []
    decoded = 0
    for start in survivors[:MAX_DECODED]:
        if sieved is not None and len(working) == 2:
            break
        decoded += 1
        candidate = loads(_with_i32(data, _offset(stop), start.value), max_texture_pixels=max_pixels)
        if _works(candidate, header_faults):
            working.append(start.value)
    listed = ", ".join(map(str, working[:8]))
    if sieved is not None:
        shown = f" ({listed}): ambiguous" if len(working) > 1 else ""
        return working, decoded, f"{sieved}; {len(working)} of the {decoded} decoded work{shown}"
    verdict = {0: "no candidate works", 1: "exactly one candidate works"}.get(
        len(working), f"{len(working)} candidates work ({listed}): ambiguous"
    )
    return working, decoded, verdict


def _search(data: bytes, model: Model, stop: Anomaly, max_pixels: int) -> tuple[int | None, Search]:
    """The one value of the count at ``stop`` that the structure singles out, if there is one."""
    pointer = stop.pointer
    s = _Structure(data, len(data) // L.VERTEX_SIZE + 1 if pointer == "/vertices" else len(model.vertices))
    found = _candidates(s, model, stop)
    survivors, sieved = _sieve(s, found)
    working, decoded, verdict = _decide(data, model, stop, survivors, sieved, max_pixels)
    report = Search(pointer, found.considered, s.walked, decoded, len(working), verdict, tuple(working))
    return (working[0] if len(working) == 1 and sieved is None else None), report


def _offset(anomaly: Anomaly) -> int:
    """The offset of a stop that names a field (every AVA104 does)."""
    if anomaly.offset is None:
        raise ValueError(f"{anomaly.code} at {anomaly.pointer} has no offset")
    return anomaly.offset


# -- salvage ----------------------------------------------------------------------------


def _is_count(pointer: str) -> bool:
    """The count fields a search can correct: vertices, patches, a texture size, a bone's vertices."""
    return (
        pointer in ("/vertices", "/patches")
        or pointer.endswith("/texture/size")
        or (pointer.startswith("/bones/") and pointer.endswith("/vertices"))
    )


def _decoded(model: Model, stop: Anomaly | None) -> Counts:
    """What the decoder read completely, and where it stopped."""
    partial_bone = stop is not None and stop.code == "AVA104" and stop.pointer.startswith("/bones/")
    where = _layout(model).size if stop is None or stop.offset is None else stop.offset
    return Counts(
        len(model.vertices), len(model.patches), len(model.patches.textures), len(model.bones) - partial_bone, where
    )


def _header(data: bytes, model: Model) -> tuple[bytes, list[str]]:
    """The bytes with magic ``B`` and version 1 (AVA101, AVA102), and what was rewritten."""
    rewritten: list[str] = []
    if model.magic != L.MAGIC:
        data = L.MAGIC + data[1:]
        rewritten.append(f"/header/magic: {model.magic.hex()} -> 42 ('B')")
    if model.version != L.VERSION:
        data = _with_i32(data, 5, L.VERSION)
        rewritten.append(f"/header/version: {model.version} -> 1")
    return data, rewritten


def _stored_value(stop: Anomaly) -> int:
    """The value an AVA104 count field holds, as the decoder read it."""
    return int(stop.details["value"])


def _restored(
    data: bytes,
    out: bytes,
    decoded: Counts,
    max_pixels: int,
    changed: tuple[int, ...],
    damage: tuple[Damage, ...],
    rewritten: list[str],
    search: tuple[Correction, Search] | None = None,
) -> tuple[bytes, SalvageReport]:
    """A file made whole (the header rewritten, a count corrected), verified."""
    model = _verify_restored(out, data, max_pixels, changed)
    kept = Counts(len(model.vertices), len(model.patches), len(model.patches.textures), len(model.bones), len(data))
    correction, found = search if search is not None else (None, None)
    return out, SalvageReport(
        "restored", damage, decoded, kept, Counts(), len(out), correction, found, rewritten=tuple(rewritten)
    )


def salvage_bytes(
    data: bytes, *, max_texture_pixels: int = L.DEFAULT_MAX_TEXTURE_PIXELS
) -> tuple[bytes | None, SalvageReport]:
    """Rebuild a damaged file (SPEC §9): the new bytes (None when nothing can be kept) and the report.

    Meant for the files ``fix`` refuses; a file that decodes fully comes back
    as it is (outcome ``restored``, nothing rewritten).
    """
    data = bytes(data)
    model = loads(data, max_texture_pixels=max_texture_pixels)
    damage = tuple(
        Damage(a.code, a.pointer, a.offset, a.message) for a in model.decode_failures
    )
    stop = _stop(model)
    decoded = _decoded(model, stop)
    if len(data) < L.HEADER_SIZE:
        nothing = Counts(None, None, None, None, len(data))
        note = "the file ends inside its header: there is nothing to keep"
        return None, SalvageReport("nothing", damage, decoded, Counts(), nothing, 0, notes=(note,))
    fixed, rewritten = _header(data, model)
    if stop is None:
        return _restored(data, fixed, decoded, max_texture_pixels, (), damage, rewritten)
    notes: list[str] = []
    search = None
    at_count = stop.code == "AVA104" and _stored_value(stop) < 0
    if stop.code == "AVA104" and _is_count(stop.pointer):
        if data[-L.END_ID_SIZE :] == model.header_id:
            value, search = _search(data, model, stop, max_texture_pixels)
            if value is not None:
                offset = _offset(stop)
                found = (_correction(stop, value, search), search)
                out = _with_i32(fixed, offset, value)
                return _restored(data, out, decoded, max_texture_pixels, (offset,), damage, rewritten, found)
            at_count = True
        notes.append(_count_note(stop, search, at_count))
    plan, lost, cut = _cut(data, model, stop, at_count, max_texture_pixels)
    if lost.bytes:
        notes.append("complete patch records were dropped: their corners index vertices the file does not keep")
    out = plan.encode(data)
    _verify_cut(out, data, plan, max_texture_pixels)
    kept_bytes = cut - lost.bytes
    textures = sum(_textured(data, start) for start, _ in plan.patches)
    kept = Counts(plan.vertex_count, len(plan.patches), textures, len(plan.bones), kept_bytes)
    dropped = replace(lost, bytes=len(data) - kept_bytes)
    rewritten += _cut_rewrites(data, model, plan)
    return out, SalvageReport(
        "cut", damage, decoded, kept, dropped, len(out), search=search, rewritten=tuple(rewritten), notes=tuple(notes)
    )


def _correction(stop: Anomaly, value: int, search: Search) -> Correction:
    reason = (
        f"{search.verdict} of {search.considered} considered: with {value} the "
        "file decodes completely, every index in range, closed by its header id"
    )
    return Correction(stop.pointer, _offset(stop), _stored_value(stop), value, reason)


def _count_note(stop: Anomaly, search: Search | None, at_count: bool) -> str:
    """Why a count the decoder stopped at was not corrected, and how the file is cut."""
    stored = _stored_value(stop)
    if search is not None:
        return (
            f"{stop.pointer} is {stored} and the file still ends on its header id, so the count is "
            f"wrong; {search.verdict}: the file is treated as cut at the count"
        )
    if at_count:
        return f"{stop.pointer} is {stored}, which no cut can make: the file is treated as cut at the count"
    return (
        f"{stop.pointer} is {stored} and the file does not end on its header id: it was cut, "
        "and the records that fit are kept"
    )


def _textured(data: bytes, record: int) -> bool:
    """R8: the record at ``record`` carries a texture chunk."""
    dimensions = (record + L.PATCH_FIELD_OFFSETS["width"], record + L.PATCH_FIELD_OFFSETS["height"])
    return tuple(_i32(data, at) for at in dimensions) != (0, 0)


def _cut_rewrites(data: bytes, model: Model, plan: _Plan) -> list[str]:
    """The fields a cut file gets anew: the reserved field if lost, closing flags, the end id."""
    rewritten = [] if plan.reserved is not None else ["/reserved: lost, written as 00000000"]
    for index, ((start, _), flags) in enumerate(zip(plan.bones, plan.flags, strict=False)):
        for (name, at), new in zip(L.BONE_FLAGS_OFFSETS.items(), flags, strict=False):
            old = _i32(data, start + at)
            if old != new:
                rewritten.append(f"/bones/{index}/{name}: {old} -> {new} (the tree is closed after the kept bones)")
    rewritten.append(f"/end_id: written as the header id {model.header_id.hex()}")
    return rewritten


def _cut(data: bytes, model: Model, stop: Anomaly, at_count: bool, max_pixels: int) -> tuple[_Plan, Counts, int]:
    """A file cut where decoding stopped: (plan, records dropped, offset of the cut).

    ``at_count``: a count the file contradicts is not trusted, the file is cut
    at it; otherwise the records that fit before the end are kept.
    """
    plan = _Plan(model.header_id)
    pointer = stop.pointer
    trusted = stop.code == "AVA104" and not at_count  # a cut file: the count is right, the bytes ran out
    if pointer == "/vertices":
        return _cut_in_vertices(data, plan, stop, trusted)
    plan.vertex_count = len(model.vertices)
    spans, declared, cut = _patch_spans(data, model, stop, trusted, max_pixels)
    inside = [_corners_inside(data, start, plan.vertex_count) for start, _ in spans]
    plan.patches = [span for span, ok in zip(spans, inside, strict=True) if ok]
    lost = [span for span, ok in zip(spans, inside, strict=True) if not ok]
    lost_bytes = sum(end - start for start, end in lost)
    lost_textures = sum(_textured(data, start) for start, _ in lost)
    if pointer.startswith("/patches"):
        patches = None if declared is None else declared - len(spans) + len(lost)
        textures = lost_textures + pointer.endswith("/texture/size")
        return plan, Counts(0, patches, textures, None, lost_bytes), cut
    if pointer == "/reserved":
        return plan, Counts(0, len(lost), lost_textures, None, lost_bytes), _offset(stop)
    cut = _keep_bones(model, plan, stop)
    return plan, Counts(0, len(lost), lost_textures, int(pointer != "/end_id"), lost_bytes), cut


def _cut_in_vertices(data: bytes, plan: _Plan, stop: Anomaly, trusted: bool) -> tuple[_Plan, Counts, int]:
    """A file cut in its vertices keeps those read whole; a vertex count it contradicts keeps none."""
    if not trusted:
        return plan, Counts(None, None, None, None), L.HEADER_SIZE
    plan.vertex_count = (len(data) - plan.vertices_offset) // L.VERTEX_SIZE
    dropped = Counts(_stored_value(stop) - plan.vertex_count, None, None, None)
    return plan, dropped, plan.vertices_offset + L.VERTEX_SIZE * plan.vertex_count


def _patch_spans(
    data: bytes, model: Model, stop: Anomaly, trusted: bool, max_pixels: int
) -> tuple[list[tuple[int, int]], int | None, int]:
    """The complete patch records of a cut file, the patch count it declares (None when not trusted),
    and where the records end."""
    layout = _layout(model)
    if stop.pointer == "/patches":
        if not trusted:
            return [], None, _offset(stop)
        spans, cut = _fitting_records(data, _offset(stop), max_pixels)
        return spans, _stored_value(stop), cut
    count_offset = _known(layout.patch_count_offset)
    spans = _record_ends(model)
    return spans, _i32(data, count_offset), spans[-1][1] if spans else count_offset + L.COUNT_SIZE


def _keep_bones(model: Model, plan: _Plan, stop: Anomaly) -> int:
    """Keep the reserved field and the bones read whole, the tree closed after them: where they end."""
    layout, pointer = _layout(model), stop.pointer
    plan.reserved = model.reserved
    kept = _index(pointer) if pointer.startswith("/bones/") else len(model.bones)
    plan.bones = [(bone.offset, bone.end) for bone in layout.bones[:kept]]
    plan.flags = _closing_flags(model, kept)
    if pointer == "/end_id":
        return _offset(stop)
    if kept < len(layout.bones):
        return layout.bones[kept].offset
    return plan.bones[-1][1] if plan.bones else _known(layout.reserved_offset) + L.RESERVED_SIZE


def _corners_inside(data: bytes, record: int, vertex_count: int) -> bool:
    corners = np.frombuffer(data, "<i4", 4, record)
    return bool(corners.min() >= 0 and corners.max() < vertex_count)


def _fitting_records(data: bytes, count_offset: int, max_pixels: int) -> tuple[list[tuple[int, int]], int]:
    """The complete patch records after a count too large for a cut file: the decoder reads them
    with the count set to as many as the bytes could hold."""
    fit = (len(data) - count_offset - L.COUNT_SIZE) // L.PATCH_SIZE
    model = loads(_with_i32(data, count_offset, fit), max_texture_pixels=max_pixels)
    spans = _record_ends(model)
    return spans, spans[-1][1] if spans else count_offset + L.COUNT_SIZE


# -- verification -------------------------------------------------------------------------


def _decoded_fully(out: bytes, max_pixels: int) -> Model:
    model = loads(out, max_texture_pixels=max_pixels)
    failures = model.decode_failures
    if failures:
        raise VerificationError(
            "salvage", f"salvage wrote bytes that do not decode: {failures[0].code} {failures[0].message}"
        )
    return model


def _verify_restored(out: bytes, data: bytes, max_pixels: int, count_offsets: tuple[int, ...]) -> Model:
    """A restored file decodes fully and differs from its input only in the magic, the version and the
    corrected count."""
    model = _decoded_fully(out, max_pixels)
    allowed = {0, 5, 6, 7, 8}.union(*(range(offset, offset + 4) for offset in count_offsets))
    changed = (
        set()
        if len(out) != len(data)
        else set(np.flatnonzero(np.frombuffer(out, np.uint8) != np.frombuffer(data, np.uint8)).tolist())
    )
    if len(out) != len(data) or changed - allowed:
        raise VerificationError("salvage", "salvage changed bytes of the file it did not mean to change")
    return model


def _verify_cut(out: bytes, data: bytes, plan: _Plan, max_pixels: int) -> None:
    """The output decodes fully and holds every kept record as the input holds it."""
    model = _decoded_fully(out, max_pixels)
    layout = _layout(model)
    start, length = plan.vertices_offset, L.VERTEX_SIZE * plan.vertex_count
    if len(model.vertices) != plan.vertex_count or out[start : start + length] != data[start : start + length]:
        raise VerificationError("salvage", "salvage did not keep the vertices byte for byte")
    spans = _record_ends(model)
    if len(spans) != len(plan.patches) or any(
        out[a:b] != data[c:d] for (a, b), (c, d) in zip(spans, plan.patches, strict=False)
    ):
        raise VerificationError("salvage", "salvage did not keep the patch records byte for byte")
    if len(layout.bones) != len(plan.bones) or any(
        out[bone.offset + 8 : bone.end] != data[c + 8 : d]
        for bone, (c, d) in zip(layout.bones, plan.bones, strict=False)
    ):
        raise VerificationError("salvage", "salvage did not keep the bone records byte for byte")
    if model.trailing or model.effective_end_id != model.header_id or model.header_id != plan.header_id:
        raise VerificationError("salvage", "salvage did not close the file on its header id")


# -- as a fix -----------------------------------------------------------------------------


def salvage_fix(
    data: bytes, settings: Settings | None = None, *, unsafe: bool = False, file: str = "-", explain: bool = False
) -> FixResult:
    """``fix --salvage`` of one file's bytes: a ``FixResult``; nothing is written.

    A file that ``fix`` does not refuse gets the ordinary fixes (``salvage`` is
    None). A refused one is salvaged: ``data`` is the rebuilt file, ``salvage``
    its report, ``remaining`` the findings of the rebuilt file; when nothing can
    be kept, ``refused`` says so and ``data`` is the input.
    """
    from avalint.analysis.engine import Settings, check_model
    from avalint.repair.fixer import FixResult, fix_bytes

    settings = settings or Settings.default()
    data = bytes(data)
    result = fix_bytes(data, settings, unsafe=unsafe, file=file, explain=explain)
    if result.refused is None:
        return result
    max_pixels = settings.options.max_texture_pixels
    out, report = salvage_bytes(data, max_texture_pixels=max_pixels)
    if out is None:
        return FixResult(
            file=file,
            original=data,
            data=data,
            remaining=result.remaining,
            refused="nothing salvaged: the file ends inside its header",
            salvage=report,
        )
    remaining = check_model(loads(out, max_texture_pixels=max_pixels), settings, file)
    return FixResult(file=file, original=data, data=out, remaining=tuple(remaining), salvage=report)

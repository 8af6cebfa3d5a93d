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

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from avalint.analysis.engine import Settings, run_rules
from avalint.analysis.registry import decode_failures, decode_stops
from avalint.analysis.rule import Context, Options
from avalint.format.codec import layout as L
from avalint.format.decode import loads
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
from avalint.repair.salvage_structure import BLOCK, MAX_WALKED, PROBE, WALK_BUDGET, Start, Structure

__all__ = ["MAX_DECODED", "MAX_WALKED", "WALK_BUDGET", "findings_of", "search_count"]

MAX_DECODED = 64  # §9: at most 64 candidates decoded in all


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

    def rows(self) -> Iterator[Start]:
        for values, starts, patches, counts in zip(
            self.values, self.starts, self.patches, self.vertex_counts, strict=True
        ):
            for row in zip(values.tolist(), starts.tolist(), patches.tolist(), counts.tolist(), strict=True):
                yield Start(*row)


def _vertex_candidates(s: Structure, count_offset: int) -> _Candidates:
    """n vertices put the patch count at 13 + 12n; m patches follow, or the tail when m = 0."""
    found = _Candidates()
    first = count_offset + L.COUNT_SIZE
    total = max(0, (s.size - first - L.COUNT_SIZE - L.RESERVED_SIZE - L.END_ID_SIZE) // L.VERTEX_SIZE + 1)
    found.considered = total
    for low in range(0, total, BLOCK):
        n = np.arange(low, min(low + BLOCK, total), dtype=np.int64)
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


def _run_ends(s: Structure, start: int, vertex_count: int) -> np.ndarray:
    """The ends of consecutive patch records from ``start`` whose corners index existing vertices
    (``start`` itself first): where a count of 0, 1, 2 … records would leave the reserved field."""
    ends = [np.array([start], np.int64)]
    pos, probe = start, PROBE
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
        probe = PROBE
    return np.concatenate(ends)


def _patch_candidates(s: Structure, count_offset: int, vertex_count: int) -> _Candidates:
    found = _Candidates()
    ends = _run_ends(s, count_offset + L.COUNT_SIZE, vertex_count)
    found.considered = len(ends)
    keep = np.flatnonzero(s.tail_fits(ends))
    found.add(keep, ends[keep], 0, vertex_count)
    return found


def _offset_candidates(s: Structure, first: int, last: int, patches: int, vertex_count: int) -> np.ndarray:
    """Offsets k in [0, last - first] where the rest can follow at first + k: patch records, or the tail."""
    kept = []
    for low in range(first, last + 1, BLOCK):
        at = np.arange(low, min(low + BLOCK, last + 1), dtype=np.int64)
        ok = s.corners_fit(at, vertex_count) if patches else s.tail_fits(at)
        kept.append(at[ok] - first)
    return np.concatenate(kept) if kept else np.zeros(0, np.int64)


def _texture_candidates(s: Structure, model: Model, size_offset: int, index: int) -> _Candidates:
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


def _bone_candidates(s: Structure, model: Model, count_offset: int, index: int) -> _Candidates:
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
    for low in range(0, most + 1, BLOCK):
        k = np.arange(low, min(low + BLOCK, most + 1), dtype=np.int64)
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


def _candidates(s: Structure, model: Model, stop: Anomaly) -> _Candidates:
    """The values of the count at ``stop`` that pass the numpy sieve, by the field it is."""
    pointer, offset = stop.pointer, offset_of(stop)
    if pointer == "/vertices":
        return _vertex_candidates(s, offset)
    if pointer == "/patches":
        return _patch_candidates(s, offset, len(model.vertices))
    if pointer.endswith("/texture/size"):
        return _texture_candidates(s, model, offset, index_of(pointer))
    return _bone_candidates(s, model, offset, index_of(pointer))


def _sieve(s: Structure, found: _Candidates) -> tuple[list[Start], str | None]:
    """The candidates whose walk does not rule them out, those the walk confirms first; and why the
    sieve stopped before the last candidate, if it did.

    Each walk first reads at most ``WALK_BUDGET`` patch records anew, so no candidate spends the
    bound of all walks alone; the candidates left undecided then walk again in order, sharing what
    is left of the bound (the first of them usually reads the true records to their end, and the
    others, in step with them, are then decided by a lookup).
    """
    sure: list[Start] = []
    unsure: list[Start] = []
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
    undecided: list[Start] = []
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
    data: bytes, model: Model, stop: Anomaly, survivors: list[Start], sieved: str | None, max_pixels: int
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
    if sieved is not None:  # candidates were left undecoded: no reading can be shown to be the one
        shown = f" ({listed})" if working else ""
        return f"{sieved}; {len(working)} of the {decoded} decoded work{shown}: the count is not settled"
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
    s = Structure(data, len(data) // L.VERTEX_SIZE + 1 if pointer == "/vertices" else len(model.vertices))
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

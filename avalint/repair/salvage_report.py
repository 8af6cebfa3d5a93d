"""What salvage did to one file (SPEC §9): the report ``salvage_bytes`` returns and ``FixResult`` carries.

Plain frozen dataclasses, with no part of salvage itself, so that the fixer's
result can name the report without depending on salvage (salvage builds on the
fixer: it gives a rebuilt file the ordinary fixes).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from avalint.core.wording import plural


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
class Candidate:
    """A value of a corrupted count with which the file works (§9), and the number of findings the
    default rules report for the model it reads as (R16: every severity, group 6 left out).

    ``findings`` is None when the value was the only one that works (then nothing is checked).
    ``at_least``: the count stopped once it passed the fewest findings of another reading, so the
    reading has ``findings`` or more; a file cut at the count has every reading counted in full.
    """

    value: int
    findings: int | None = None
    at_least: bool = False

    def text(self) -> str:
        if self.findings is None:
            return str(self.value)
        return f"{self.value} ({'at least ' if self.at_least else ''}{plural(self.findings, 'finding')})"


@dataclass(frozen=True)
class Search:
    """The candidates tried for a corrupted count: how many were considered, walked, decoded and worked;
    ``candidates``: those that work, in the order they were found, with their findings (R16)."""

    pointer: str
    considered: int
    walked: int
    decoded: int
    working: int
    verdict: str
    candidates: tuple[Candidate, ...] = ()

    @property
    def values(self) -> tuple[int, ...]:
        """The values that work."""
        return tuple(candidate.value for candidate in self.candidates)


@dataclass(frozen=True)
class SalvageReport:
    """What salvage did to one file (SPEC §9); ``to_dict()`` gives plain data.

    ``outcome`` is ``restored`` (the file is whole again: a count corrected, or
    the magic and version rewritten), ``cut`` (complete records kept, the rest
    dropped) or ``nothing`` (the file is cut inside its header: nothing to keep).
    ``size`` is the size of the file salvage rebuilt (0 for ``nothing``); writing
    it is the caller's business.
    """

    outcome: str
    damage: tuple[Damage, ...]
    decoded: Counts
    kept: Counts
    dropped: Counts
    size: int
    correction: Correction | None = None
    search: Search | None = None
    rewritten: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def exit_status(self) -> int:
        """§9: 0 when the file was restored whole, 1 when records were dropped or nothing was kept."""
        return 0 if self.outcome == "restored" else 1

    @property
    def candidates(self) -> tuple[Candidate, ...]:
        """The working candidates of a corrupted count, with their findings (empty when none was searched)."""
        return () if self.search is None else self.search.candidates

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def lines(self) -> list[str]:
        """The report as text, one fact a line (what salvage made, not where it went)."""
        out = [f"damage: {d.code} at {d.pointer or '/'}" + ("" if d.offset is None else f" (0x{d.offset:x})")
               + f": {d.message}" for d in self.damage]
        out.append(f"decoded: {self.decoded.text()}")
        if self.search is not None:
            s = self.search
            out.append(f"search for {s.pointer}: {s.considered} candidates considered, {s.walked} records walked, "
                       f"{s.decoded} decoded, {s.working} working: {s.verdict}")
            if len(s.candidates) > 1:
                out.append("working candidates: " + ", ".join(candidate.text() for candidate in s.candidates))
        if self.correction is not None:
            c = self.correction
            out.append(f"corrected: {c.pointer} (0x{c.offset:x}) {c.stored} -> {c.corrected}: {c.reason}")
        out.append(f"kept: {self.kept.text()}")
        out.append(f"dropped: {self.dropped.text()}")
        out.extend(f"rewritten: {field_}" for field_ in self.rewritten)
        out.extend(f"note: {note}" for note in self.notes)
        out.append(f"outcome: {self.outcome}, a file of {self.size} bytes" if self.outcome != "nothing"
                   else "outcome: nothing could be kept; no file written")
        return out

"""What a check reports (SPEC §3): typed, data only; reporters turn it into text."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any


class Severity(str, Enum):
    """How serious a finding is, ordered by rank: ``ERROR > WARNING > INFO``.

    A ``str`` enum (``Severity.ERROR == "error"``) whose comparisons follow the
    rank, not the alphabet, so ``max()`` and ``sorted()`` of severities mean
    what they say; a level name ("warning") compares as its severity.
    """

    INFO = "info"
    WARNING = "warning"
    ERROR = "error"

    @property
    def rank(self) -> int:
        """0 for info, 1 for warning, 2 for error."""
        return _RANK[self]

    def __str__(self) -> str:
        return self.value

    def _other_rank(self, other: object) -> int | None:
        if isinstance(other, Severity):
            return other.rank
        if isinstance(other, str) and other in _BY_VALUE:
            return _BY_VALUE[other].rank
        return None

    def __lt__(self, other: object) -> bool:
        rank = self._other_rank(other)
        return NotImplemented if rank is None else self.rank < rank

    def __le__(self, other: object) -> bool:
        rank = self._other_rank(other)
        return NotImplemented if rank is None else self.rank <= rank

    def __gt__(self, other: object) -> bool:
        rank = self._other_rank(other)
        return NotImplemented if rank is None else self.rank > rank

    def __ge__(self, other: object) -> bool:
        rank = self._other_rank(other)
        return NotImplemented if rank is None else self.rank >= rank

    __hash__ = str.__hash__


_RANK = {Severity.INFO: 0, Severity.WARNING: 1, Severity.ERROR: 2}
_BY_VALUE = {level.value: level for level in Severity}


class Applicability(str, Enum):
    """Whether a fix runs by default (``safe``) or only when unsafe fixes are asked for."""

    SAFE = "safe"
    UNSAFE = "unsafe"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, slots=True)
class Fix:
    """The fix a diagnostic offers: ``applicability`` (safe or unsafe) and a one-line description."""

    applicability: Applicability
    description: str

    def to_dict(self) -> dict[str, Any]:
        return {"applicability": self.applicability.value, "description": self.description}


# The ``data`` of a finding that has none: one shared mapping, never changed.
NO_DATA: dict = {}


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One finding (SPEC §3).

    Compact, as a file can have millions: slots, no per-instance dictionary; the
    file name, code, rule name, severity and fix are shared between the findings
    that have them in common (the engine makes one ``Fix`` per rule and kind).

    ``offset`` and ``length`` are the byte range in the file it is about (None
    where there is none), ``pointer`` its RFC 6901 path in the decoded model,
    ``fix`` None or the fix offered. ``str()`` is the one-line form of the
    ``concise`` output (``file:0x1f: AVA301 [error] message``); ``to_dict()`` is
    the object of the ``json`` output.
    """

    file: str
    code: str
    rule: str
    severity: Severity
    message: str
    offset: int | None
    length: int | None
    pointer: str
    fix: Fix | None
    # The rule's structured facts (patch, side, vertex …: plain JSON values), for
    # whoever draws or links a finding; never parsed back from ``message``. Not
    # part of equality, nor of the §3 JSON object.
    data: dict = field(default_factory=NO_DATA.copy, compare=False, repr=False)
    # What tells this finding apart from others of its code at the same pointer
    # (the side of a patch, the other patch): part of its fingerprint (SPEC §8).
    key: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready object of the ``json`` output (SPEC §3)."""
        return {
            "file": self.file,
            "code": self.code,
            "rule": self.rule,
            "severity": self.severity.value,
            "message": self.message,
            "offset": self.offset,
            "length": self.length,
            "pointer": self.pointer,
            "fix": None if self.fix is None else self.fix.to_dict(),
        }

    def __str__(self) -> str:
        where = f"{self.file}:0x{self.offset:x}:" if self.offset is not None else f"{self.file}:"
        return f"{where} {self.code} [{self.severity.value}] {self.message}"

    def __lt__(self, other: object) -> bool:
        """Diagnostics sort as reports list them: by ``sort_key``."""
        if not isinstance(other, Diagnostic):
            return NotImplemented
        return self.sort_key() < other.sort_key()

    def sort_key(self) -> tuple:
        """File, then byte offset (findings without one last), code and pointer."""
        return (self.file, self.offset is None, self.offset or 0, self.code, self.pointer)


@dataclass(frozen=True, slots=True)
class Tally:
    """Findings counted, not held: ``count`` findings of ``code`` in ``file`` with this severity and kind
    of fix (None: no fix), left out where the output did not need each one (SPEC §3's fields of each
    are not kept). Reports count them with the findings they hold."""

    file: str
    code: str
    rule: str
    severity: Severity
    fix: Applicability | None
    count: int


@dataclass(frozen=True)
class Keep:
    """How many findings of a file are held in full; the rest are counted (``Tally``), never built.

    ``per_code``: the first of each code (the ``text`` format shows 20 of a rule in a
    file); ``per_file``: the first of the file (``--max-findings``). "First" is the
    order reports list findings in (``Diagnostic.sort_key``). None: no cap.
    """

    per_code: int | None = None
    per_file: int | None = None

    @property
    def limit(self) -> int | None:
        """The most findings of one code that can be held."""
        caps = [cap for cap in (self.per_code, self.per_file) if cap is not None]
        return min(caps) if caps else None


def merge_tallies(tallies: Iterable[Tally]) -> list[Tally]:
    """One ``Tally`` per file, code, severity and kind of fix, in code order."""
    counts: Counter = Counter()
    for tally in tallies:
        counts[tally.file, tally.code, tally.rule, tally.severity, tally.fix] += tally.count
    ordered = sorted(counts.items(), key=lambda item: (item[0][0], item[0][1], "" if item[0][4] is None
                                                       else item[0][4].value))
    return [Tally(file, code, rule, severity, fix, count)
            for (file, code, rule, severity, fix), count in ordered if count]


def json_ready(value: Any) -> Any:
    """``value`` as JSON types: bytes as hex, tuples and arrays as lists, numpy numbers as numbers."""
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, (bytes, bytearray, memoryview)):
        return bytes(value).hex()
    if isinstance(value, dict):
        return {str(key): json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(item) for item in value]
    tolist = getattr(value, "tolist", None)  # numpy scalars and arrays
    if callable(tolist):
        return json_ready(tolist())
    return value

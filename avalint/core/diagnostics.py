"""What a check reports (SPEC §3): typed, data only; reporters turn it into text."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum
from typing import Any, Protocol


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


class Said(Protocol):
    """What a finding says that its rule worked out for it alone (a ``Problem`` has these)."""

    @property
    def pointer(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def data(self) -> dict: ...
    @property
    def key(self) -> str: ...


class Source(Protocol):
    """Where a ``Diagnostic`` reads its fields: one finding's own record, or the rows of a crowd of
    findings of one rule in one file (``engine``'s), which the diagnostic names by its row."""

    file: str
    code: str
    rule: str
    severity: Severity

    def offset_of(self, row: int) -> int | None: ...
    def length_of(self, row: int) -> int | None: ...
    def fix_of(self, row: int) -> Fix | None: ...
    def said(self, row: int) -> Said: ...


@dataclass(frozen=True, slots=True)
class _Alone:
    """The fields of a finding held on its own (the ``Source`` of one diagnostic)."""

    file: str
    code: str
    rule: str
    severity: Severity
    message: str
    offset: int | None
    length: int | None
    pointer: str
    fix: Fix | None
    data: dict
    key: str

    def offset_of(self, row: int) -> int | None:
        return self.offset

    def length_of(self, row: int) -> int | None:
        return self.length

    def fix_of(self, row: int) -> Fix | None:
        return self.fix

    def said(self, row: int) -> _Alone:
        return self


class Diagnostic:
    """One finding (SPEC §3).

    Compact, as a file can have millions: two slots, a ``Source`` and a row in
    it. A finding made on its own holds its fields in a record; one of a crowd
    (a rule's finding per vertex) is a row of the crowd's columns, and its
    message, pointer and data are worked out when read. Either way the fields
    are the same, and so are equality, order, ``str()`` and ``to_dict()``.

    ``offset`` and ``length`` are the byte range in the file it is about (None
    where there is none), ``pointer`` its RFC 6901 path in the decoded model,
    ``fix`` None or the fix offered. ``str()`` is the one-line form of the
    ``concise`` output (``file:0x1f: AVA301 [error] message``); ``to_dict()`` is
    the object of the ``json`` output. ``data`` holds the rule's structured
    facts (patch, side, vertex …: plain JSON values), for whoever draws or links
    a finding; never parsed back from ``message``, and not part of equality nor
    of the §3 JSON object. ``key`` tells this finding apart from others of its
    code at the same pointer (the side of a patch, the other patch): part of its
    fingerprint (SPEC §8).
    """

    __slots__ = ("_row", "_source")
    _source: Source
    _row: int

    def __init__(
        self, file: str, code: str, rule: str, severity: Severity, message: str, offset: int | None,
        length: int | None, pointer: str, fix: Fix | None, data: dict | None = None, key: str = "",
    ) -> None:
        alone = _Alone(file, code, rule, severity, message, offset, length, pointer, fix,
                       NO_DATA if data is None else data, key)
        object.__setattr__(self, "_source", alone)
        object.__setattr__(self, "_row", 0)

    @classmethod
    def of_row(cls, source: Source, row: int) -> Diagnostic:
        """The finding of ``row`` in ``source`` (a crowd's), its fields read from there when asked for."""
        diagnostic = cls.__new__(cls)
        object.__setattr__(diagnostic, "_source", source)
        object.__setattr__(diagnostic, "_row", row)
        return diagnostic

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"a Diagnostic cannot be changed (setting {name!r})")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"a Diagnostic cannot be changed (deleting {name!r})")

    def __reduce__(self) -> tuple:
        return (Diagnostic.of_row, (self._source, self._row))

    @property
    def file(self) -> str:
        """The file's name as reports show it."""
        return self._source.file

    @property
    def code(self) -> str:
        """The rule's code (``AVA301``)."""
        return self._source.code

    @property
    def rule(self) -> str:
        """The rule's name (``rle-overrun``)."""
        return self._source.rule

    @property
    def severity(self) -> Severity:
        """How serious it is (a configuration may change the rule's default)."""
        return self._source.severity

    @property
    def offset(self) -> int | None:
        """Where in the file the bytes it is about start; None where there are none."""
        return self._source.offset_of(self._row)

    @property
    def length(self) -> int | None:
        """How many bytes it is about; None where there are none."""
        return self._source.length_of(self._row)

    @property
    def fix(self) -> Fix | None:
        """The fix offered, or None."""
        return self._source.fix_of(self._row)

    @property
    def message(self) -> str:
        """What is wrong, with the actual values."""
        return self._source.said(self._row).message

    @property
    def pointer(self) -> str:
        """Its RFC 6901 path in the decoded model (``/patches/7/corners/2``)."""
        return self._source.said(self._row).pointer

    @property
    def data(self) -> dict:
        """The rule's structured facts (plain JSON values); not part of equality nor of the JSON object."""
        return self._source.said(self._row).data

    @property
    def key(self) -> str:
        """What tells it apart from others of its code at the same pointer (part of its fingerprint)."""
        return self._source.said(self._row).key

    def replace(self, **changes: Any) -> Diagnostic:
        """A copy with ``changes`` (field names as keywords), held on its own."""
        fields = {"file": self.file, "code": self.code, "rule": self.rule, "severity": self.severity,
                  "message": self.message, "offset": self.offset, "length": self.length, "pointer": self.pointer,
                  "fix": self.fix, "data": self.data, "key": self.key}
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"a Diagnostic has no field {', '.join(sorted(unknown))}")
        return Diagnostic(**{**fields, **changes})

    def _fields(self) -> tuple:
        said = self._source.said(self._row)
        return (self.file, self.code, self.rule, self.severity, said.message, self.offset, self.length,
                said.pointer, self.fix, said.key)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Diagnostic):
            return NotImplemented
        return self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())

    def __repr__(self) -> str:
        names = ("file", "code", "rule", "severity", "message", "offset", "length", "pointer", "fix", "key")
        return "Diagnostic(" + ", ".join(f"{name}={value!r}" for name, value in zip(names, self._fields(),
                                                                                     strict=True)) + ")"

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready object of the ``json`` output (SPEC §3)."""
        said = self._source.said(self._row)
        fix = self.fix
        return {
            "file": self.file,
            "code": self.code,
            "rule": self.rule,
            "severity": self.severity.value,
            "message": said.message,
            "offset": self.offset,
            "length": self.length,
            "pointer": said.pointer,
            "fix": None if fix is None else fix.to_dict(),
        }

    def __str__(self) -> str:
        offset = self.offset
        where = f"{self.file}:0x{offset:x}:" if offset is not None else f"{self.file}:"
        return f"{where} {self.code} [{self.severity.value}] {self.message}"

    def __lt__(self, other: object) -> bool:
        """Diagnostics sort as reports list them: by ``sort_key``."""
        if not isinstance(other, Diagnostic):
            return NotImplemented
        return self.sort_key() < other.sort_key()

    def sort_key(self) -> tuple:
        """File, then byte offset (findings without one last), code and pointer."""
        offset = self.offset
        return (self.file, offset is None, offset or 0, self.code, self.pointer)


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

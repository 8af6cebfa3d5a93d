"""What a check reports (SPEC §3): typed, data only; reporters turn it into text."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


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
    SAFE = "safe"
    UNSAFE = "unsafe"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Fix:
    applicability: Applicability
    description: str

    def to_dict(self) -> dict:
        return {"applicability": self.applicability.value, "description": self.description}


@dataclass(frozen=True)
class Diagnostic:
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
    data: dict = field(default_factory=dict, compare=False, repr=False)
    # What tells this finding apart from others of its code at the same pointer
    # (the side of a patch, the other patch): part of its fingerprint (SPEC §8).
    key: str = ""

    def to_dict(self) -> dict:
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

    def sort_key(self) -> tuple:
        return (self.file, self.offset is None, self.offset or 0, self.code, self.pointer)

"""What a check reports (SPEC §3): typed, data only; reporters turn it into text."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


class Severity(str, Enum):
    INFO = "info"
    WARNING = "warning"
    ERROR = "error"

    @property
    def rank(self) -> int:
        return _RANK[self]

    def __str__(self) -> str:
        return self.value


_RANK = {Severity.INFO: 0, Severity.WARNING: 1, Severity.ERROR: 2}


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

"""What a check reports (SPEC §3): typed, data only; reporters turn it into text."""

from __future__ import annotations

from dataclasses import dataclass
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

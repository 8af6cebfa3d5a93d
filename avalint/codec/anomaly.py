"""What the decoder noticed in the bytes, recorded instead of raised (SPEC §7)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Anomaly:
    """Something the decoder noticed in the bytes, recorded instead of raised.

    ``code`` is the catalog code of the rule that reports it; ``offset`` and
    ``length`` are absolute byte positions in the file; ``details`` carries the
    numbers a message or a fix needs.
    """

    code: str
    pointer: str
    offset: int | None
    length: int | None
    message: str
    details: dict = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: code, pointer, offset, length, message and details."""
        from avalint.diagnostics import json_ready

        return {
            "code": self.code,
            "pointer": self.pointer,
            "offset": self.offset,
            "length": self.length,
            "message": self.message,
            "details": json_ready(self.details),
        }


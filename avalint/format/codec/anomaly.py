"""What the decoder noticed in the bytes, recorded instead of raised (SPEC §7)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from avalint.core.diagnostics import json_ready
from avalint.format.codes import message


@dataclass(frozen=True, eq=False)
class Anomaly:
    """Something the decoder noticed in the bytes, recorded instead of raised.

    ``code`` is the catalog code of the rule that reports it; ``offset`` and
    ``length`` are absolute byte positions in the file; ``details`` carries the
    numbers its rule reports and a fix needs, ``context`` the few more its
    message says (a packet's offset in its chunk, a texture's size). The
    decoder records numbers; ``message`` is worded from them by the one table
    of ``avalint.format.codes``.
    """

    code: str
    pointer: str
    offset: int | None
    length: int | None
    details: dict[str, Any] = field(default_factory=dict)
    context: dict[str, Any] = field(default_factory=dict, repr=False)

    @cached_property
    def message(self) -> str:
        """What the decoder saw, in words."""
        return message(self)

    def _key(self) -> tuple[str, str, int | None, int | None, str]:
        return (self.code, self.pointer, self.offset, self.length, self.message)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Anomaly):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: code, pointer, offset, length, message and details."""
        return {
            "code": self.code,
            "pointer": self.pointer,
            "offset": self.offset,
            "length": self.length,
            "message": self.message,
            "details": json_ready(self.details),
        }

"""Stable fingerprints of findings (SPEC §4 SARIF ``partialFingerprints``, §8 baseline).

A fingerprint is built from the code and the pointer, never the offset, so a
finding keeps its identity when unrelated bytes before it change size. Within a
file every fingerprint is unique (§8): a rule that reports several findings at
one pointer (AVA212-AVA214 name a patch; AVA214 fires once per open side) gives
each a ``key`` (the side, the other patch) that tells them apart, and findings
that would still share code, pointer and key get their rank among them.

The scheme is versioned: ``SCHEME`` names it wherever fingerprints are written
(SARIF's ``partialFingerprints`` key); the baseline format 1 uses this scheme.
Version 2 added the key and the rank; a finding without either has the digest
version 1 gave it.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from collections.abc import Iterable

from avalint.core.diagnostics import Diagnostic

SCHEME = "avalint/v2"


def fingerprint(code: str, pointer: str, key: str = "", rank: int = 0) -> str:
    """The SHA-256 hex digest of code, pointer and (when set) key and rank."""
    parts = [code, pointer]
    if key or rank:
        parts.append(key)
    if rank:
        parts.append(str(rank))
    return hashlib.sha256("\0".join(parts).encode("utf-8", "surrogateescape")).hexdigest()


def fingerprints(diagnostics: Iterable[Diagnostic]) -> list[str]:
    """The fingerprint of each of one file's findings, in order, all distinct."""
    seen: Counter = Counter()
    found = []
    for d in diagnostics:
        identity = (d.code, d.pointer, d.key)
        found.append(fingerprint(d.code, d.pointer, d.key, seen[identity]))
        seen[identity] += 1
    return found

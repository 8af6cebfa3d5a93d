"""AVA103 unexpected-eof

What it checks
    The file holds every field its layout calls for: it does not end inside a
    count, a vertex, a patch record, a texture size, the reserved field, a bone
    record or the end id. The finding names the field (its pointer), where it
    starts, and how many of its bytes are missing.

Why it matters
    A cut-short file is usually an interrupted download or write. Decoding stops
    at the cut: nothing after it is checked, and ``avalint fix`` refuses the
    file (SPEC §7).

Example
    A 305-byte file cut to 303 bytes, inside its end id: "the file ends inside
    the end id at 0x12d: it needs 4 bytes, 2 remain (2 missing)", pointer
    ``/end_id``. (A count that promises more records than remain is AVA104.)

Fix
    None: the missing bytes cannot be recovered from the file.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.format import codes

RULE = Rule.decoded(
    codes.UNEXPECTED_EOF,
    fix_applicability=None,
    summary="the file ends inside a field; names the field and the missing byte count",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(
        ctx, RULE.code, fixable=False, advice="the file is cut short: restore it from a complete copy"
    )

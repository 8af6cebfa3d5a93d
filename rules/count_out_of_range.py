"""AVA104 count-out-of-range

What it checks
    Every count and size field — the vertex count, the patch count, each
    texture's size, each bone's vertex count — is not negative and does not
    need more bytes than remain in the file. The check is made before anything
    is allocated from the count (SPEC §7).

Why it matters
    A count that is too large is how a damaged or hostile file makes a reader
    allocate gigabytes or read past the end. Decoding stops at the bad count:
    nothing after it is checked, and ``avalint fix`` refuses the file.

Example
    A 50-byte file whose vertex count is 1000000: 12000000 bytes are needed,
    37 remain.

Fix
    None: there is no telling which of the count and the data is wrong.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.format import codes

RULE = Rule.decoded(
    codes.COUNT_OUT_OF_RANGE,
    fix_applicability=None,
    summary="a count or size is negative or needs more bytes than remain; decoding stops there",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(
        ctx, RULE.code, fixable=False, advice="decoding stopped here: the file is damaged or cut short"
    )

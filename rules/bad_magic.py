"""AVA101 bad-magic

What it checks
    The first byte of the file is the magic byte ``B`` (0x42) of SPEC §1.

Why it matters
    A file that does not start with ``B`` is not an AVA file, or its start was
    damaged. avalint reads on as if the magic were right, so the findings that
    follow say how much of the rest still looks like AVA; ``avalint fix``
    refuses the file (SPEC §7).

Example
    A file starting ``41 41 56 41 31 …`` ("AAVA1…"): the magic byte is 0x41.

Fix
    None: a wrong first byte means the file is something else, or damaged in a
    way no rewrite can know how to undo.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.format import codes

RULE = Rule.decoded(
    codes.BAD_MAGIC,
    fix_applicability=None,
    summary="the first byte is not `B`; decoding goes on as if it were",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(
        ctx, RULE.code, fixable=False, advice="check that this is an AVA file, or restore it from a good copy"
    )

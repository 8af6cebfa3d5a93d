"""AVA102 unsupported-version

What it checks
    The version field of the header (the i32 at offset 5) is 1, the only
    version SPEC §1 defines.

Why it matters
    A reader of version 1 cannot know the layout of any other version. avalint
    reads on with the v1 layout, so later findings may be artefacts of the
    wrong layout; ``avalint fix`` refuses the file (SPEC §7).

Example
    ``42 41 56 41 31 02 00 00 00 …``: version 2.

Fix
    None: rewriting the version would claim a layout the data may not have.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.format import codes

RULE = Rule.decoded(
    codes.UNSUPPORTED_VERSION,
    fix_applicability=None,
    summary="version ≠ 1; decoding goes on with the v1 layout",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(
        ctx, RULE.code, fixable=False, advice="findings after the header may come from reading the wrong layout"
    )

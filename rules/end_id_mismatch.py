"""AVA105 end-id-mismatch

What it checks
    The 4-byte end id that closes the file equals the 4-byte id of the header
    (R3).

Why it matters
    The two ids bracket the file; a mismatch means the file was spliced together
    from two files, damaged, or written by a broken exporter.

Example
    A header id ``41564131`` ("AVA1") closed by ``00000000``.

Fix
    Safe: the end id is rewritten to equal the header id. Nothing else changes.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.format import codes
from avalint.format.model import Model

RULE = Rule.decoded(
    codes.END_ID_MISMATCH,
    fix_applicability=Applicability.SAFE,
    summary="the end id differs from the header id",
    fix_summary="rewrite the end id to equal the header id",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(ctx, "AVA105", advice="run `avalint fix` to rewrite the end id")


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.rebuilt(model, end_id=model.header_id)

"""AVA304 rle-slack

What it checks
    A texture's channel rows use up its chunk exactly (R10): no bytes are left
    between the end of the last channel row and the end of the ``size`` bytes.

Why it matters
    Readers that trust ``size`` skip the slack; readers that do not may read it
    as the next patch. Slack often means the texture was meant to be larger,
    or that the size was padded by the writer.

Example
    A 1 x 1 texture ``00 10 00 20 00 30 00 40`` followed by ``ff 00``: 2 bytes
    of slack.

Fix
    Unsafe: the slack is dropped and the texture re-packed canonically (R14).
    The pixels stay, but bytes that might have been meant as pixel data are
    thrown away, so the fix needs ``--unsafe-fixes``. When packets also
    overrun their rows (AVA301 without a fix), there is no fix: re-packing
    would clip them too.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis import edit
from avalint.analysis.facts import repack_losses
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.format import codes
from avalint.format.model import Model

RULE = Rule.decoded(
    codes.RLE_SLACK,
    fix_applicability=Applicability.UNSAFE,
    summary="bytes are left in the chunk after the last channel row",
    fix_summary="drop the slack and re-pack the texture",
)


def check(ctx: Context) -> Iterator[Problem]:
    textures = ctx.model.patches.textures
    for problem in problems_from_anomalies(ctx, RULE.code):
        if "AVA301" in repack_losses(textures[problem.data["patch"]]):
            # Dropping the slack would also clip the overrunning packets, which have no fix (AVA301).
            problem.fixable = False
            problem.message += "; its packets also overrun their rows, so no fix is offered: re-export the texture"
        else:
            problem.message += "; check the texture's dimensions, or run `avalint fix --unsafe-fixes` to drop them"
        yield problem


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.repack_textures(model, {problem.data["patch"] for problem in problems})

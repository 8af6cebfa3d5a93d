"""AVA302 rle-noop

What it checks
    No texture uses the PackBits control byte −128 (0x80), the no-op that
    SPEC R11 allows readers to skip but that conforming writers never emit.
    One finding per texture, with the number of no-ops and the offset of the
    first.

Why it matters
    Some readers treat 0x80 as a run or a literal instead of skipping it and
    then decode the rest of the texture shifted; a no-op is also a sign of a
    hand-made or damaged chunk.

Example
    A channel row packed as ``80 01 10 20``: a no-op, then the literal
    ``10 20``.

Fix
    Safe: the texture is re-packed canonically (R14); its pixels are those of
    the reading that skips the no-ops, so nothing changes but the packing.
    Not offered when the texture has another defect that re-packing would
    repair with a loss (truncated data padded, slack dropped, an overrun
    clipped: AVA303, AVA304, AVA301) or when its pixels cannot be decoded at
    all (R12): the fix of that other finding, if it has one, re-packs it.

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
    codes.RLE_NOOP,
    fix_applicability=Applicability.SAFE,
    summary="the −128 no-op control byte is used",
    fix_summary="re-pack the texture without no-ops",
)


def check(ctx: Context) -> Iterator[Problem]:
    textures = ctx.model.patches.textures
    for problem in problems_from_anomalies(ctx, RULE.code):
        if repack_losses(textures[problem.data["patch"]]):
            # A safe fix keeps the content: re-packing here would also pad, drop or clip.
            problem.fixable = False
            problem.message += "; the texture has other defects, and re-packing it would change its pixels"
        else:
            problem.message += "; run `avalint fix` to re-pack the rows"
        yield problem


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.repack_textures(model, {problem.data["patch"] for problem in problems})

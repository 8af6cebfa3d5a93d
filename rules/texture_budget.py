"""AVA603 texture-budget

What it checks
    Every texture is at most ``max-texture-side`` pixels wide and tall, and the
    file's textures together hold at most ``max-total-texture-pixels`` pixels
    (width × height, summed). Each limit is judged only when it is set.
    Dimensions are read from the patch record, so a texture too large to
    decode (AVA306) is judged too; malformed dimensions (AVA305) are not. On a
    file that stopped decoding, the textures read so far are a lower bound of
    the total: it is reported only when that bound already exceeds the budget.

Why it matters
    Texture memory is the budget a mobile title runs out of first: a
    4096 × 4096 RGBA texture takes 64 MB once decoded. Limits per texture and
    per file keep an asset within what its target loads.

Example
    With ``max-texture-side = 1024``, patch 17 with a 2048 × 512 texture is
    reported at ``/patches/17/texture``; with ``max-total-texture-pixels =
    1000000``, a file whose textures hold 1310720 pixels is reported at
    ``/patches``.

Fix
    None: scale the texture down in an image editor, or check the file with a
    profile that allows more.

Options
    - `max-texture-side` (default: none): the most pixels a texture may be wide, or tall.
    - `max-total-texture-pixels` (default: none): the most pixels (width × height) a file's textures may hold together.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural
from avalint.rules._budget import at_least, limit, over, texture_sizes, total_pixels

RULE = Rule(
    code="AVA603",
    name="texture-budget",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="a texture wider or taller than `max-texture-side`, or the file's textures together hold more pixels "
    "than `max-total-texture-pixels`",
    options=("max-texture-side", "max-total-texture-pixels"),
)


def check(ctx: Context) -> Iterator[Problem]:
    side = limit(ctx, "max-texture-side")
    if side is not None:
        for index, width, height in texture_sizes(ctx.model):
            if max(width, height) > side:
                yield Problem(
                    f"/patches/{index}/texture",
                    f"the texture of patch {index} is {width} x {height}, {plural(max(width, height), 'pixel')} "
                    f"{'wide' if width >= height else 'tall'}: {over(ctx, 'max-texture-side')}; scale it down",
                    data={"patch": index, "width": width, "height": height, "limit": side},
                )
    total_limit = limit(ctx, "max-total-texture-pixels")
    if total_limit is not None:
        total = total_pixels(ctx.model)
        if total > total_limit:
            textures = sum(1 for _ in texture_sizes(ctx.model))
            yield Problem(
                "/patches",
                f"the file's {plural(textures, 'texture')} hold{'s' if textures == 1 else ''} "
                f"{at_least(ctx.model)}{plural(total, 'pixel')}, "
                f"{over(ctx, 'max-total-texture-pixels')}; scale textures down or share them",
                data={"value": total, "limit": total_limit, "textures": textures},
            )

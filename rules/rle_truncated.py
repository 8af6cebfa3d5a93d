"""AVA303 rle-truncated

What it checks
    A texture's data holds every channel row: the 4 × height rows of
    ``width`` bytes are all complete before the chunk ends (R10). The finding
    points at the row the data runs out in (``/patches/P/texture/rows/Y/CHANNEL``)
    and says how many pixel bytes are missing.

Why it matters
    The missing part of the image is undefined: readers show garbage, zeros or
    nothing, or reject the file. It usually means the size field and the data
    were written by different steps, or the data was cut.

Example
    A 2 x 1 texture whose chunk is ``01 10 20 01 30 40 01 50 60``: the alpha
    row is missing, 2 pixel bytes.

Fix
    Unsafe: the missing pixel bytes are set to zero and the texture is
    re-packed canonically (R14). The image is completed with made-up
    (transparent black) pixels, so the fix needs ``--unsafe-fixes``.
    When the rows run short only because packets overrun them and the data
    read as one stream fills the texture exactly, the safe fix of AVA301
    repairs the texture with every pixel, and the message says so. When
    packets overrun their rows and no reading fills the texture (AVA301 without
    a fix), or the data could never fill it (R12), there is no fix.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis import edit
from avalint.analysis.facts import repack_losses
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.core.wording import plural
from avalint.format import codes
from avalint.format.model import Model

RULE = Rule.decoded(
    codes.RLE_TRUNCATED,
    fix_applicability=Applicability.UNSAFE,
    summary="the data ends before every channel row is complete",
    fix_summary="pad the missing pixels with zero and re-pack the texture",
)


def check(ctx: Context) -> Iterator[Problem]:
    textures = ctx.model.patches.textures
    for problem in problems_from_anomalies(ctx, RULE.code):
        texture = textures[problem.data["patch"]]
        if not texture.fillable:
            # R12: padding would make nearly all of the texture up from nothing.
            problem.fixable = False
            problem.message += (
                f"; its {plural(len(texture.chunk), 'byte')} could never fill {texture.width} x "
                f"{texture.height} pixels "
                "(PackBits expands at most 64:1): re-export the texture"
            )
        elif "AVA301" in repack_losses(texture):
            # Padding would also clip the overrunning packets, which have no fix (AVA301).
            problem.fixable = False
            problem.message += (
                "; its packets also overrun their rows and no reading of the data fills the texture, "
                "so padding it would also cut the overruns: re-export the texture"
            )
        elif texture.scan is not None and texture.scan.stream_exact:
            # Rows run short because packets overran them; AVA301's safe fix re-packs every pixel.
            problem.data["repaired_by"] = "AVA301"
            problem.message += (
                "; its packets overrun their rows and the data read as one stream fills the texture "
                "exactly (AVA301): run `avalint fix` to re-pack the rows"
            )
        else:
            problem.message += "; re-export the texture, or run `avalint fix --unsafe-fixes` to pad it with zeros"
        yield problem


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    # Texture.pixels zero-fills what the rows do not reach.
    return edit.repack_textures(model, {problem.data["patch"] for problem in problems})

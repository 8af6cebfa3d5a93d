"""AVA305 texture-dimensions

What it checks
    A texture's width and height are both positive. (0, 0) means "no texture"
    (R8); a negative dimension, or exactly one of them zero, is malformed. The
    chunk of a malformed texture is skipped by its size and not decoded.

Why it matters
    There is no image of −3 × 4 or 0 × 16 pixels. Readers that compute the
    image size from such dimensions allocate nonsense or crash; readers that
    see one zero may take the patch as untextured and then misread the size
    field and the data as the next patch.

Example
    A patch record whose width is 0 and height is 16, followed by a size of 40
    and 40 bytes of data.

Fix
    Unsafe: the texture is dropped and the patch becomes untextured (width and
    height 0, no size, no data). Its data is lost, so the fix needs
    ``--unsafe-fixes``.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.format import codes
from avalint.format.model import Model, Patches

RULE = Rule.decoded(
    codes.TEXTURE_DIMENSIONS,
    fix_applicability=Applicability.UNSAFE,
    summary="width or height negative, or exactly one of them zero",
    fix_summary="drop the texture (the patch becomes untextured)",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(
        ctx, RULE.code, advice="re-export the texture, or run `avalint fix --unsafe-fixes` to drop it"
    )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    dropped = {problem.data["patch"] for problem in problems}
    textures = {index: texture for index, texture in model.patches.textures.items() if index not in dropped}
    patches = Patches(model.patches.corners, model.patches.controls, model.patches.attributes, textures)
    return edit.rebuilt(model, patches=patches)

"""AVA306 texture-too-large

What it checks
    A texture has at most ``max-texture-pixels`` pixels (width × height). A
    texture over the limit is skipped undecoded: its chunk is kept as it is,
    and the RLE rules (AVA301–AVA304, AVA307) do not look at it.

Why it matters
    Decoding allocates 4 bytes a pixel: a 30000 × 30000 texture needs 3.6 GB.
    The limit keeps a hostile or broken file from exhausting memory (SPEC §7),
    and a texture that large in a patch model is almost surely a mistake.

Example
    With the default limit of 16777216 (4096 × 4096), a texture of
    8192 × 4096 = 33554432 pixels.

Fix
    None: shrink the texture, or raise ``max-texture-pixels`` if it is meant
    to be that large.

Options
    - `max-texture-pixels` (default: 16777216): the most pixels (width × height) a texture may have before it is reported and left undecoded.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.format import codes
from avalint.format.codec import layout as L

RULE = Rule.decoded(
    codes.TEXTURE_TOO_LARGE,
    fix_applicability=None,
    summary="width × height exceeds `max-texture-pixels`; the chunk is skipped undecoded",
    options=("max-texture-pixels",),
    from_anomalies=False,
)

_ADVICE = "; shrink the texture, or raise max-texture-pixels if it is meant to be this large"


def check(ctx: Context) -> Iterator[Problem]:
    # The engine decodes with ctx.options.max_texture_pixels, so the decoder's
    # anomalies are the findings; a model decoded with a higher limit is also
    # held to the limit in force now.
    reported = set()
    for problem in problems_from_anomalies(ctx, RULE.code, fixable=False):
        reported.add(problem.data.get("patch"))
        problem.message += _ADVICE
        yield problem
    limit = ctx.options.max_texture_pixels
    layout = ctx.model.layout
    for index, texture in sorted(ctx.model.patches.textures.items()):
        pixels = texture.width * texture.height
        if index in reported or not texture.dimensions_valid or pixels <= limit:
            continue
        offset = None
        if layout is not None and index < len(layout.patch_offsets):
            offset = int(layout.patch_offsets[index]) + L.PATCH_FIELD_OFFSETS["width"]
        yield Problem(
            f"/patches/{index}/texture/width",
            f"the texture of patch {index} is {texture.width} x {texture.height} = {pixels} pixels, over the "
            f"limit of {limit} (max-texture-pixels)" + _ADVICE,
            offset,
            None if offset is None else 8,
            fixable=False,
            data={"width": texture.width, "height": texture.height, "limit": limit, "patch": index},
        )

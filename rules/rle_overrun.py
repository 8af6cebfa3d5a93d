"""AVA301 rle-overrun

What it checks
    No PackBits packet of a texture produces bytes past the end of its channel
    row (R10, R11: "packing never extends beyond a scan line"). The texture is
    read row by row, each channel row holding exactly ``width`` bytes; a packet
    that would go further is reported once for its row, with the pointer of the
    row (``/patches/P/texture/rows/Y/CHANNEL``) and the packet's bytes.

Why it matters
    Readers disagree about an overrunning packet: some clip it at the row end,
    some let it spill into the next row, some reject the file. The same file
    then shows different images in different tools. Overruns are typically
    written by a packer that packed the whole image as one stream.

Example
    A 2 x 2 texture whose green row of pixel row 1 is ``fe 78`` (repeat 0x78
    three times): the packet runs 1 byte past the 2-byte row.

Fix
    Safe, when the chunk read as one continuous packet stream yields exactly
    width × height × 4 bytes and ends on its last byte: that reading is what
    the writer meant, and re-packing it row by row (R14) keeps every pixel.
    Otherwise there is no fix: no reading of the data is clearly the intended
    one, and the finding has no fix.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.format import codes
from avalint.format.model import Anomaly, Model, Texture

RULE = Rule.decoded(
    codes.RLE_OVERRUN,
    fix_applicability=Applicability.SAFE,
    summary="a packet runs past its channel row",
    fix_summary="re-pack the texture row by row from its continuous-stream reading",
)


def _stream_exact(anomaly: Anomaly) -> bool:
    return bool(anomaly.details.get("stream_exact"))


def check(ctx: Context) -> Iterator[Problem]:
    for problem in problems_from_anomalies(ctx, RULE.code, fixable=_stream_exact):
        if problem.fixable:
            problem.message += (
                "; read as one stream the data fills the texture exactly: "
                "run `avalint fix` to re-pack the rows"
            )
        else:
            problem.message += (
                "; read as one stream it does not fill the texture exactly either, so no fix is safe: "
                "re-export the texture"
            )
        yield problem


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    # Texture.pixels decodes a stream-exact chunk by its continuous-stream reading;
    # a texture whose scan does not say stream-exact is never touched (safe fix).
    textures = model.patches.textures
    indices = {
        problem.data["patch"] for problem in problems
        if problem.fixable and _stream_exact_now(textures[problem.data["patch"]])
    }
    return edit.repack_textures(model, indices)


def _stream_exact_now(texture: Texture) -> bool:
    """The texture still has its stored chunk, and its scan says it reads as one exact stream."""
    scan = texture.scan
    return scan is not None and scan.stream_exact

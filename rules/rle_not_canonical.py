"""AVA307 rle-not-canonical

What it checks
    A texture whose packing is valid — no overrun, no no-op, not truncated, no
    slack — is no longer than its canonical packing: the shortest PackBits
    encoding of each channel row (R14). The finding quotes both sizes. Only
    stored textures that can be decoded are looked at (not AVA305, AVA306).

Why it matters
    It is not an error: every reader decodes the texture the same way. But a
    writer that packs everything as literals, or splits runs, makes files
    larger than they need to be, and two files with the same pixels then
    differ byte for byte.

Example
    A 4 x 1 texture whose red row ``07 07 07 07`` is stored as the literal
    ``03 07 07 07 07`` (5 bytes) instead of the run ``fd 07`` (2 bytes).

Fix
    Safe: the texture is re-packed canonically (R14). The pixels stay exactly
    the same.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.core.wording import plural
from avalint.format.codec import rle
from avalint.format.model import Model

RULE = Rule(
    code="AVA307",
    name="rle-not-canonical",
    severity=Severity.INFO,
    fix_applicability=Applicability.SAFE,
    summary="the packing is valid but longer than the canonical one",
    fix_summary="re-pack the texture canonically",
)


def _shortest_possible(width: int, height: int) -> int:
    """A lower bound of any packing: each channel row needs a 2-byte packet per 128 bytes (R11)."""
    return 4 * height * 2 * -(-width // rle.MAX_PACKET)


def check(ctx: Context) -> Iterator[Problem]:
    layout = ctx.model.layout
    for index, texture in sorted(ctx.model.patches.textures.items()):
        if not texture.stored or not texture.decodable:
            continue
        stored = len(texture.chunk)
        if stored <= _shortest_possible(texture.width, texture.height):
            continue  # nothing shorter exists: no need to decode
        scan = texture.scan
        if scan is None or not scan.ok:
            continue  # AVA301–AVA304 report it, and their fixes re-pack it
        # scan.ok: the per-row reading is the texture; channel rows, no pixel array.
        planes = rle.decode_rows(texture.chunk, texture.width, texture.height)
        canonical = rle.encoded_size(planes)
        if stored <= canonical:
            continue
        offset = None
        if layout is not None and index in layout.texture_size_offsets:
            offset = layout.texture_size_offsets[index] + 4
        yield Problem(
            f"/patches/{index}/texture",
            f"the {texture.width} x {texture.height} texture of patch {index} is packed in {plural(stored, 'byte')}, "
            f"but its canonical packing (R14) takes {canonical}: run `avalint fix` to re-pack it "
            f"({plural(stored - canonical, 'byte')} smaller)",
            offset,
            None if offset is None else stored,
            data={"patch": index, "size": stored, "canonical": canonical},
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.repack_textures(model, {problem.data["patch"] for problem in problems})

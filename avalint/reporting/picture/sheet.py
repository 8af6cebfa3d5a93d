"""Textures as pictures: each one as it decodes (R10: row 0 at the top), and one contact sheet of all.

A texture with findings (AVA301–AVA304, AVA307 …) is shown as avalint decodes
it, with a frame in its worst severity's color and its codes under it; one
that is never decoded (AVA305, AVA306, or a chunk too short for its size, R12)
gets a grey cell saying so.

A preview (on the sheet, in the HTML report) is ``PREVIEW_MIN`` to
``PREVIEW_MAX`` pixels on its long side, by nearest neighbour only: a small
texture is scaled up by a whole factor, so pixel art stays crisp; a large one is
decimated, and decoded only in the rows it shows where its chunk allows (every
channel row read on its own, R10: the scan knows where each starts). Textures
are decoded one at a time and let go, so memory does not grow with their number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from avalint.core.diagnostics import Diagnostic, Severity
from avalint.format.codec import rle
from avalint.format.model import Model, Texture, TextureError
from avalint.reporting.picture.legend import line_height, text_width, write_text
from avalint.reporting.picture.marks import COLORS
from avalint.reporting.reporters import texture_findings

PREVIEW_MIN, PREVIEW_MAX = 128, 256  # the long side of a preview, in pixels
CELL = PREVIEW_MIN  # the side of a sheet's cell for a texture that is not decoded
LABEL_SIZE = 11
FRAME = 3
GAP = 8
MAX_COLUMNS = 12
MAX_CELLS = 256  # cells of up to 256² pixels: the sheet stays under 100 MB
BACKGROUND = (255, 255, 255, 255)


@dataclass
class Entry:
    """One patch's texture (``decoded``: it can be) and the findings about it."""

    patch: int
    width: int
    height: int
    texture: Texture
    findings: list[Diagnostic] = field(default_factory=list)

    @property
    def decoded(self) -> bool:
        return self.texture.has_pixels

    @property
    def worst(self) -> Severity | None:
        return max((d.severity for d in self.findings), key=lambda s: s.rank, default=None)

    @property
    def codes(self) -> list[str]:
        return sorted({d.code for d in self.findings})

    def pixels(self) -> np.ndarray | None:
        """The decoded pixels (None when they cannot be), decoded now and let go of by the texture:
        the caller holds the only reference."""
        try:
            pixels = self.texture.pixels if self.decoded else None
        except TextureError:
            pixels = None
        self.texture.release_pixels()
        return pixels

    def preview(self) -> np.ndarray | None:
        """The preview's RGBA pixels over a checkerboard (None when not decoded)."""
        if not self.decoded:
            return None
        step = preview_step(self.width, self.height)
        sampled = _decimated(self.texture, step) if step > 1 else None
        if sampled is None:
            pixels = self.pixels()
            if pixels is None:
                return None
            sampled = pixels[::step, ::step].copy() if step > 1 else pixels
            del pixels
        return thumbnail(sampled, upscale(self.width, self.height))


def entries(model: Model, diagnostics: list[Diagnostic]) -> list[Entry]:
    """Every texture of the model in patch order; nothing is decoded yet."""
    findings = texture_findings(diagnostics)
    textures = model.patches.textures
    return [Entry(index, textures[index].width, textures[index].height, textures[index], findings.get(index, []))
            for index in sorted(textures)]


def preview_step(width: int, height: int) -> int:
    """Rows and columns a preview keeps one of: the long side brought to at most ``PREVIEW_MAX``."""
    return max(1, -(-max(width, height) // PREVIEW_MAX))


def upscale(width: int, height: int) -> int:
    """The whole factor a preview is scaled up by: the long side brought to at least ``PREVIEW_MIN``."""
    return max(1, -(-PREVIEW_MIN // max(width, height, 1)))


def _decimated(texture: Texture, step: int) -> np.ndarray | None:
    """Pixel rows 0, step, 2·step … at columns 0, step … decoded from those rows' bytes only, or None
    where the chunk must be read whole (not stored, truncated, or repaired as one stream, AVA301)."""
    scan = texture.scan if texture.stored else None
    if scan is None or scan.truncated_offset is not None or (len(scan.overruns) and scan.stream_exact):
        return None
    chunk = texture.chunk
    offsets = scan.row_offsets
    rows = []
    for y in range(0, texture.height, step):
        start = int(offsets[4 * y])
        end = int(offsets[4 * y + 4]) if 4 * y + 4 < len(offsets) else scan.consumed
        planes = rle.decode_rows(chunk[start:end], texture.width, 1)
        rows.append(rle.planes_to_pixels(planes, texture.width, 1)[0, ::step])
    return np.stack(rows)


def thumbnail(pixels: np.ndarray, factor: int) -> np.ndarray:
    """``pixels`` scaled up ``factor`` times by nearest neighbour, over a checkerboard (alpha shows)."""
    image = np.repeat(np.repeat(pixels, factor, axis=0), factor, axis=1).astype(np.float64)
    th, tw = image.shape[:2]
    checks = ((np.arange(th)[:, None] // 8 + np.arange(tw)[None, :] // 8) % 2) * 40 + 200
    alpha = image[..., 3:] / 255
    rgb = image[..., :3] * alpha + checks[..., None] * (1 - alpha)
    return np.dstack([np.round(rgb), np.full((th, tw), 255)]).astype(np.uint8)


def _labels(entry: Entry) -> list[str]:
    first = f"patch {entry.patch}  {entry.width} x {entry.height}"
    if not entry.decoded:
        return [first, "not decoded" + (f" ({', '.join(entry.codes)})" if entry.codes else "")]
    return [first, ", ".join(entry.codes)] if entry.codes else [first]


def contact_sheet(listed: list[Entry]) -> np.ndarray:
    """One RGBA picture of every texture (at most ``MAX_CELLS``), labelled with its patch number;
    each is decoded in turn and let go once drawn."""
    shown = listed[:MAX_CELLS]
    line = line_height(LABEL_SIZE)
    side = max([CELL, *(max(preview_size(e.width, e.height)) for e in shown if e.decoded)])
    cell_w = max(side, *(text_width(text, LABEL_SIZE) for e in shown for text in _labels(e))) if shown else side
    cell_w += 2 * FRAME
    cell_h = side + 2 * FRAME + 2 * line
    columns = max(1, min(MAX_COLUMNS, math.ceil(math.sqrt(len(shown))) if shown else 1))
    rows = max(1, math.ceil(len(shown) / columns))
    notes = [f"… and {len(listed) - len(shown)} more textures"] if len(listed) > len(shown) else []
    if not listed:
        notes = ["no textures"]
    height = GAP + rows * (cell_h + GAP) + len(notes) * line
    width = GAP + columns * (cell_w + GAP)
    sheet = np.empty((height, width, 4), np.uint8)
    sheet[...] = BACKGROUND
    for k, entry in enumerate(shown):
        x, y = GAP + (k % columns) * (cell_w + GAP), GAP + (k // columns) * (cell_h + GAP)
        _cell(sheet, x, y, entry)
    for k, text in enumerate(notes):
        write_text(sheet, GAP, GAP + rows * (cell_h + GAP) + k * line, text, LABEL_SIZE)
    return sheet


def preview_size(width: int, height: int) -> tuple[int, int]:
    """(height, width) of a texture's preview."""
    step, factor = preview_step(width, height), upscale(width, height)
    return -(-max(height, 1) // step) * factor, -(-max(width, 1) // step) * factor


def _cell(sheet: np.ndarray, x: int, y: int, entry: Entry) -> None:
    image = entry.preview()
    if image is None:
        image = np.full((CELL, CELL, 4), (170, 170, 170, 255), np.uint8)
    h, w = image.shape[:2]
    if entry.worst is not None:
        color = np.round(np.array(COLORS[entry.worst]) * 255)
        sheet[y:y + h + 2 * FRAME, x:x + w + 2 * FRAME, :3] = color
    sheet[y + FRAME:y + FRAME + h, x + FRAME:x + FRAME + w] = image
    for k, text in enumerate(_labels(entry)):
        write_text(sheet, x, y + h + 2 * FRAME + k * line_height(LABEL_SIZE), text, LABEL_SIZE)

"""Textures as pictures: each one as it decodes (R10: row 0 at the top), and one contact sheet of all.

A texture with findings (AVA301–AVA304, AVA307 …) is shown as avalint decodes
it, with a frame in its worst severity's color and its codes under it; one
that is never decoded (AVA305, AVA306, or a chunk too short for its size, R12)
gets a grey cell saying so.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from avalint.core.diagnostics import Diagnostic, Severity
from avalint.format.model import Model, TextureError
from avalint.reporting.picture.legend import line_height, text_width, write_text
from avalint.reporting.picture.marks import COLORS

CELL = 128  # the longest side of a texture on the sheet
LABEL_SIZE = 11
FRAME = 3
GAP = 8
MAX_COLUMNS = 12
MAX_CELLS = 1024
BACKGROUND = (255, 255, 255, 255)
_TEXTURE_POINTER = re.compile(r"^/patches/(\d+)/texture(?:/|$)")


@dataclass
class Entry:
    """One patch's texture: its pixels (None when not decoded) and the findings about it."""

    patch: int
    width: int
    height: int
    pixels: np.ndarray | None
    findings: list[Diagnostic] = field(default_factory=list)

    @property
    def worst(self) -> Severity | None:
        return max((d.severity for d in self.findings), key=lambda s: s.rank, default=None)

    @property
    def codes(self) -> list[str]:
        return sorted({d.code for d in self.findings})


def texture_findings(diagnostics: list[Diagnostic]) -> dict[int, list[Diagnostic]]:
    """The findings about each patch's texture, by the patch their pointer names."""
    found: dict[int, list[Diagnostic]] = {}
    for d in diagnostics:
        match = _TEXTURE_POINTER.match(d.pointer)
        if match:
            found.setdefault(int(match.group(1)), []).append(d)
    return found


def entries(model: Model, diagnostics: list[Diagnostic]) -> list[Entry]:
    """Every texture of the model in patch order, decoded where it can be."""
    findings = texture_findings(diagnostics)
    listed = []
    for index in sorted(model.patches.textures):
        texture = model.patches.textures[index]
        pixels = None
        if texture.has_pixels:
            try:
                pixels = texture.pixels
            except TextureError:
                pixels = None
        listed.append(Entry(index, texture.width, texture.height, pixels, findings.get(index, [])))
    return listed


def thumbnail(pixels: np.ndarray, side: int) -> np.ndarray:
    """``pixels`` scaled (nearest) so the longest side is at most ``side``, over a checkerboard (alpha shows)."""
    height, width = pixels.shape[:2]
    scale = min(1.0, side / max(width, height)) if max(width, height) > side else min(side // max(width, height), 8)
    th, tw = max(1, int(round(height * scale))), max(1, int(round(width * scale)))
    rows = np.minimum((np.arange(th) * height) // th, height - 1)
    columns = np.minimum((np.arange(tw) * width) // tw, width - 1)
    image = pixels[rows][:, columns].astype(np.float64)
    checks = ((np.arange(th)[:, None] // 8 + np.arange(tw)[None, :] // 8) % 2) * 40 + 200
    alpha = image[..., 3:] / 255
    rgb = image[..., :3] * alpha + checks[..., None] * (1 - alpha)
    return np.dstack([np.round(rgb), np.full((th, tw), 255)]).astype(np.uint8)


def _labels(entry: Entry) -> list[str]:
    first = f"patch {entry.patch}  {entry.width} x {entry.height}"
    if entry.pixels is None:
        return [first, "not decoded" + (f" ({', '.join(entry.codes)})" if entry.codes else "")]
    return [first, ", ".join(entry.codes)] if entry.codes else [first]


def contact_sheet(listed: list[Entry]) -> np.ndarray:
    """One RGBA picture of every texture (at most ``MAX_CELLS``), labelled with its patch number."""
    shown = listed[:MAX_CELLS]
    line = line_height(LABEL_SIZE)
    cell_w = max(CELL, *(text_width(text, LABEL_SIZE) for e in shown for text in _labels(e))) if shown else CELL
    cell_w += 2 * FRAME
    cell_h = CELL + 2 * FRAME + 2 * line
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


def _cell(sheet: np.ndarray, x: int, y: int, entry: Entry) -> None:
    if entry.pixels is None:
        image = np.full((CELL, CELL, 4), (170, 170, 170, 255), np.uint8)
    else:
        image = thumbnail(entry.pixels, CELL)
    h, w = image.shape[:2]
    if entry.worst is not None:
        color = np.round(np.array(COLORS[entry.worst]) * 255)
        sheet[y:y + h + 2 * FRAME, x:x + w + 2 * FRAME, :3] = color
    sheet[y + FRAME:y + FRAME + h, x + FRAME:x + FRAME + w] = image
    for k, text in enumerate(_labels(entry)):
        write_text(sheet, x, y + CELL + 2 * FRAME + k * line_height(LABEL_SIZE), text, LABEL_SIZE)

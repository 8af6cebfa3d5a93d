"""Text in pictures: the legend in a render's top-left corner, the labels of a contact sheet.

The glyphs come from Pillow's built-in font as a coverage mask; everything
else is numpy, composited onto the pixels here.
"""

from __future__ import annotations

import numpy as np

PAD = 6
BOX = (255, 255, 255)
BOX_ALPHA = 0.85
INK = (20, 20, 20)


def font_size(width: int, height: int) -> int:
    return max(10, min(width, height) // 50)


def line_height(size: int) -> int:
    return size + size // 2


def legend_height(lines: int, height: int, width: int | None = None) -> int:
    """Rows the legend of ``lines`` lines takes in a picture ``height`` (and ``width``) high."""
    return min(height, 2 * PAD + line_height(font_size(width or height, height)) * lines)


def write_text(pixels: np.ndarray, x: int, y: int, text: str, size: int, ink=INK) -> None:
    """Draw ``text`` with its top-left corner at (x, y) into ``pixels`` (H, W, 4) uint8, in place, clipped."""
    # Imported here for start-up time: only this path needs it.
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default(size=size)
    height, width = pixels.shape[:2]
    w, h = min(int(font.getlength(text)) + 2, width - x), min(line_height(size), height - y)
    if w <= 0 or h <= 0:
        return
    mask = Image.new("L", (w, h), 0)
    ImageDraw.Draw(mask).text((0, 0), text, fill=255, font=font)
    cover = np.asarray(mask, np.float64)[..., None] / 255
    region = pixels[y:y + h, x:x + w].astype(np.float64)
    region[..., :3] = region[..., :3] * (1 - cover) + np.array(ink) * cover
    region[..., 3:] = np.maximum(region[..., 3:], 255 * cover)
    pixels[y:y + h, x:x + w] = np.round(region).astype(np.uint8)


def text_width(text: str, size: int) -> int:
    # Imported here for start-up time: only this path needs it.
    from PIL import ImageFont

    return int(ImageFont.load_default(size=size).getlength(text))


def draw_legend(pixels: np.ndarray, entries: list[tuple[tuple[float, float, float], str]], notes: list[str]) -> None:
    """Draw ``entries`` (RGB 0–1 swatch, text) and ``notes`` (text) into ``pixels`` (H, W, 4) uint8, in place."""
    height, width = pixels.shape[:2]
    size = font_size(width, height)
    line = line_height(size)
    swatch = size
    lines = [(color, text) for color, text in entries] + [(None, text) for text in notes]
    box_w = min(width, 2 * PAD + swatch + PAD + max(text_width(text, size) for _, text in lines))
    box_h = legend_height(len(lines), height, width)
    region = pixels[:box_h, :box_w].astype(np.float64)
    region[..., :3] = region[..., :3] * (1 - BOX_ALPHA) + np.array(BOX) * BOX_ALPHA
    region[..., 3] = np.maximum(region[..., 3], 255 * BOX_ALPHA)
    for k, (color, _) in enumerate(lines):
        if color is not None:
            top = PAD + k * line + (line - swatch) // 2
            region[top:top + swatch, PAD:PAD + swatch, :3] = np.array(color) * 255
    pixels[:box_h, :box_w] = np.round(region).astype(np.uint8)
    for k, (color, text) in enumerate(lines):
        write_text(pixels, PAD + (swatch + PAD if color is not None else 0), PAD + k * line, text, size)

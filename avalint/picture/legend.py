"""The legend in the picture's top-left corner: a swatch and a line per code drawn, then notes.

The glyphs come from Pillow's built-in font; they are composited onto the
numpy pixels here, over a light, mostly opaque box.
"""

from __future__ import annotations

import numpy as np

PAD = 6
BOX = (255, 255, 255)
BOX_ALPHA = 0.85
INK = (20, 20, 20)


def _font_size(width: int, height: int) -> int:
    return max(10, min(width, height) // 50)


def legend_height(lines: int, height: int, width: int | None = None) -> int:
    """Rows the legend of ``lines`` lines takes in a picture ``height`` (and ``width``) high."""
    size = _font_size(width or height, height)
    return min(height, 2 * PAD + (size + size // 2) * lines)


def draw_legend(pixels: np.ndarray, entries: list[tuple[tuple[float, float, float], str]], notes: list[str]) -> None:
    """Draw ``entries`` (RGB 0–1 swatch, text) and ``notes`` (text) into ``pixels`` (H, W, 4) uint8, in place."""
    from PIL import Image, ImageDraw, ImageFont

    height, width = pixels.shape[:2]
    size = _font_size(width, height)
    font = ImageFont.load_default(size=size)
    line = size + size // 2
    swatch = size
    lines = [(color, text) for color, text in entries] + [(None, text) for text in notes]
    text_width = max(int(font.getlength(text)) for _, text in lines)
    box_w = min(width, 2 * PAD + swatch + PAD + text_width)
    box_h = legend_height(len(lines), height, width)
    mask = Image.new("L", (box_w, box_h), 0)
    draw = ImageDraw.Draw(mask)
    for k, (color, text) in enumerate(lines):
        x = PAD + (swatch + PAD if color is not None else 0)
        draw.text((x, PAD + k * line), text, fill=255, font=font)
    ink = np.asarray(mask, np.float64)[..., None] / 255
    region = pixels[:box_h, :box_w].astype(np.float64)
    region[..., :3] = region[..., :3] * (1 - BOX_ALPHA) + np.array(BOX) * BOX_ALPHA
    region[..., 3] = np.maximum(region[..., 3], 255 * BOX_ALPHA)
    region[..., :3] = region[..., :3] * (1 - ink) + np.array(INK) * ink
    for k, (color, _) in enumerate(lines):
        if color is not None:
            top = PAD + k * line + (line - swatch) // 2
            region[top:top + swatch, PAD:PAD + swatch, :3] = np.array(color) * 255
    pixels[:box_h, :box_w] = np.round(region).astype(np.uint8)

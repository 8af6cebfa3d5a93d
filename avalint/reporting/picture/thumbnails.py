"""Small pictures for the HTML report: a render of a file with its findings, and its textures with findings.

``check`` asks for them for the first files with findings and stores them in
their ``FileReport``; the HTML reporter only embeds the PNG bytes.
"""

from __future__ import annotations

from avalint.reporting.picture.render import View, png_bytes, render
from avalint.reporting.picture.sheet import entries, thumbnail

VIEW = View(width=320, height=240, legend=False)
TEXTURE_SIDE = 96
MAX_TEXTURES = 16  # texture thumbnails per file


def thumbnails_of(data: bytes, diagnostics: list, max_texture_pixels: int):
    """A ``reporters.Thumbnails`` of a file's bytes and the findings to mark."""
    from avalint.format.decode import loads
    from avalint.reporting.reporters import Thumbnails

    model = loads(data, max_texture_pixels=max_texture_pixels)
    picture = render(model, diagnostics, VIEW)
    textures: dict[int, bytes | None] = {}
    for entry in entries(model, diagnostics):
        if entry.findings and len(textures) < MAX_TEXTURES:
            textures[entry.patch] = None if entry.pixels is None else png_bytes(thumbnail(entry.pixels, TEXTURE_SIDE))
    return Thumbnails(picture.png(), textures, picture.notes)

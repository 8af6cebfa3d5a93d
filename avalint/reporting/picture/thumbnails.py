"""Small pictures for the HTML report: a render of a file with its findings and their legend, and its
textures with findings as previews (at least 128 pixels on the long side, nearest neighbour).

``check`` asks for them for the first files with findings and stores them in
their ``FileReport``; the HTML reporter only embeds the PNG bytes.
"""

from __future__ import annotations

from collections.abc import Callable

from avalint.reporting.picture.render import View, png_bytes, render
from avalint.reporting.picture.sheet import entries

VIEW = View(width=320, height=240)  # the direction chosen for the model, with the legend of what is marked
MAX_TEXTURES = 16  # texture thumbnails per file


def thumbnails_of(data: bytes, diagnostics: list, max_texture_pixels: int,
                  salvage: Callable[[bytes, int], tuple[bytes, str] | None] | None = None):
    """A ``reporters.Thumbnails`` of a file's bytes and the findings to mark. A file that does not
    decode fully is drawn as ``salvage`` (bytes, max-texture-pixels -> the bytes kept and the note
    saying so, or None) keeps it, when given; as far as it was read otherwise."""
    # Imported here for start-up time: only this path needs it.
    from avalint.format.decode import loads
    from avalint.reporting.reporters import Thumbnails

    model = loads(data, max_texture_pixels=max_texture_pixels)
    damage = None
    kept = salvage(data, max_texture_pixels) if salvage is not None and not model.complete else None
    if kept is not None:
        data, damage = kept
        model = loads(data, max_texture_pixels=max_texture_pixels)
    picture = render(model, diagnostics, VIEW, damage=damage)
    textures: dict[int, bytes | None] = {}
    for entry in entries(model, diagnostics):
        if entry.findings and len(textures) < MAX_TEXTURES:
            preview = entry.preview()  # decimated where the chunk allows, one texture at a time
            textures[entry.patch] = None if preview is None else png_bytes(preview)
    return Thumbnails(picture.png(), textures, picture.notes)

"""``avalint textures FILE -o DIR``: every texture as ``DIR/patch-<index>.png``, and ``--sheet`` a contact sheet.

Pixels are RGBA with row 0 at the top (R10), as avalint decodes them (R11),
decoded one texture at a time. Textures that are never decoded (AVA305, AVA306,
R12) are not written; they are named on standard error and listed on the sheet
as not decoded. A model without textures is said to have none (exit 0).
"""

from __future__ import annotations

import os

import click

from avalint.cli.common import Failure, reporting_errors
from avalint.cli.pictures import input_options, load, write_into, write_png


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("file", type=click.Path())
@click.option("-o", "--output", "directory", metavar="DIR", default=None,
              help="Write each texture as DIR/patch-<index>.png (the directory is created if needed).")
@click.option("--sheet", "sheet", metavar="PNG", default=None,
              help="Also write one contact sheet of all textures (- for standard output).")
@input_options
def textures(file, directory, sheet, common):
    """Write the textures of FILE as PNG files (- reads standard input)."""
    with reporting_errors(common.verbose):
        # Imported here for start-up time: only this path needs it.
        from avalint.reporting.picture.render import png_bytes
        from avalint.reporting.picture.sheet import contact_sheet, entries

        if directory is None and sheet is None:
            raise Failure("nothing to write: give -o DIR, --sheet PNG, or both")
        # Findings are only drawn on the sheet: without one, decoding is all it takes.
        loaded = load(file, common, findings=sheet is not None)
        listed = entries(loaded.model, loaded.diagnostics)
        if directory is not None:
            try:
                os.makedirs(directory, exist_ok=True)
            except OSError as error:
                raise Failure(f"cannot create {directory}: {error.strerror or error}") from None
            for entry in listed:
                pixels = entry.pixels()  # one texture decoded at a time, let go once written
                if pixels is not None:
                    write_into(directory, f"patch-{entry.patch}.png", png_bytes(pixels))
                del pixels
        if sheet is not None:
            write_png(sheet, png_bytes(contact_sheet(listed)))
        if not listed:
            click.echo(f"avalint: no texture in {loaded.display}", err=True)
        for entry in listed:
            if not entry.decoded:
                why = not_decoded(loaded.model.patches.textures[entry.patch])
                click.echo(f"avalint: warning: {loaded.display}: the {entry.width} x {entry.height} texture of "
                           f"patch {entry.patch} is not decoded ({why}); not written", err=True)


def not_decoded(texture) -> str:
    """Why a texture has no pixels, in the words of the rule that reports it."""
    if not texture.dimensions_valid:
        return "malformed dimensions, AVA305"
    if not texture.decodable:
        return f"more than max-texture-pixels = {texture.max_pixels}, AVA306"
    return "its data cannot fill it, AVA303"

"""``avalint render FILE -o preview.png``: a picture of the model with its findings marked (R15).

Options are turned into a ``picture.render.View``; the drawing itself is in
``avalint.reporting.picture``. ``-`` reads standard input, ``-o -`` writes the PNG to
standard output.
"""

from __future__ import annotations

import re

import click

from avalint.cli.common import Failure, reporting_errors
from avalint.cli.pictures import input_options, load, salvaged_bytes, write_png

VIEW_NAMES = ("auto", "iso", "front", "back", "left", "right", "top", "bottom")
_SIZE = re.compile(r"^(\d+)(?:x(\d+))?$")
_COLOR = re.compile(r"^#?([0-9a-fA-F]{6})$")
NAMED_COLORS = {"white": (255, 255, 255), "black": (0, 0, 0)}


def parse_size(text: str, most: int) -> tuple[int, int]:
    """``W`` or ``WxH`` in pixels, each 16 … ``most``."""
    match = _SIZE.match(text.strip().lower())
    if not match:
        raise Failure(f"--size {text}: expected W or WxH in pixels, e.g. 800 or 1024x768")
    width = int(match.group(1))
    height = int(match.group(2) or width)
    if not (16 <= width <= most and 16 <= height <= most):
        raise Failure(f"--size {text}: each side must be 16 to {most} pixels")
    return width, height


def parse_background(text: str) -> tuple[int, int, int] | None:
    """``transparent``, ``white``, ``black`` or ``#rrggbb``."""
    value = text.strip().lower()
    if value == "transparent":
        return None
    if value in NAMED_COLORS:
        return NAMED_COLORS[value]
    match = _COLOR.match(value)
    if not match:
        raise Failure(f"--background {text}: expected transparent, white, black or #rrggbb")
    digits = match.group(1)
    red, green, blue = (int(digits[k : k + 2], 16) for k in (0, 2, 4))
    return red, green, blue


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("file", type=click.Path())
@click.option("-o", "--output", "output", required=True, metavar="PNG",
              help="Where to write the picture (- for standard output).")
@click.option("--size", "size", default="800", show_default=True, metavar="W[xH]", help="Picture size in pixels.")
@click.option("--view", "view_name", type=click.Choice(VIEW_NAMES), default="auto", show_default=True,
              help="Direction to look from; auto: the one that best shows the patches the findings are about "
                   "(else the textured ones, else the most surface), or a sheet of views when no one shows "
                   "them all (-v says which).")
@click.option("--azimuth", type=float, default=None,
              help="Degrees about the up (+y) axis, 0 = front; overrides --view.")
@click.option("--elevation", type=float, default=None, help="Degrees above the horizon, 90 = top; overrides --view.")
@click.option("--resolution", type=click.IntRange(2, 64), default=None,
              help="Grid points per patch side [default: from the patch count, 16 down to 2].")
@click.option("--no-textures", "no_textures", is_flag=True, help="Draw base colors only.")
@click.option("--findings/--no-findings", default=True, show_default=True,
              help="Tint patches, draw edges and vertices named by findings, with a legend.")
@click.option("--background", default="transparent", show_default=True, metavar="COLOR",
              help="transparent, white, black or #rrggbb.")
@input_options
def render(file, output, size, view_name, azimuth, elevation, resolution, no_textures, findings, background, common):
    """Draw FILE as a PNG with its findings marked (- reads standard input)."""
    with reporting_errors(common.verbose):
        # Imported here for start-up time: only this path needs it.
        from avalint.reporting.picture.render import MAX_SIDE, VIEWS, View
        from avalint.reporting.picture.render import render as draw

        width, height = parse_size(size, MAX_SIDE)
        named_azimuth, named_elevation = (None, None) if view_name == "auto" else VIEWS[view_name]
        view = View(
            width=width, height=height,
            azimuth=named_azimuth if azimuth is None else azimuth,
            elevation=named_elevation if elevation is None else elevation,
            resolution=resolution, textures=not no_textures, findings=findings,
            background=parse_background(background),
        )
        loaded = load(file, common, findings, partial="the picture shows what salvage would keep")
        model, diagnostics, damage = salvaged(loaded, findings)
        picture = draw(model, diagnostics, view, damage=damage)
        if picture.left_out:
            click.echo(f"avalint: warning: {loaded.display}: {picture.left_out} of {picture.patches} patches left out "
                       "(coordinates non-finite or beyond 1e30, or corners out of range)", err=True)
        if common.verbose:
            chosen = picture.choice.describe() if picture.choice else "view ({}): as asked".format(
                "; ".join(f"azimuth {a:g}°, elevation {e:.1f}°" for a, e in picture.views))
            click.echo(f"avalint: {loaded.display}: {chosen}", err=True)
        write_png(output, picture.png())


def salvaged(loaded, findings: bool):
    """The model to draw, its findings and the damage note: for a file that does not decode fully,
    what ``fix --salvage`` would keep of it, checked as ``check`` would; otherwise the file as it is.
    When salvage keeps nothing, what was read."""
    model = loaded.model
    if model.complete:
        return model, loaded.diagnostics, None
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.engine import check_model
    from avalint.format.decode import loads

    limit = loaded.settings.options.max_texture_pixels
    found = salvaged_bytes(loaded.data, limit)
    if found is None:
        return model, loaded.diagnostics, None
    data, damage = found
    kept = loads(data, max_texture_pixels=limit)
    diagnostics = check_model(kept, loaded.settings, loaded.display) if findings else []
    for texture in kept.patches.textures.values():
        texture.release_pixels()
    return kept, diagnostics, damage

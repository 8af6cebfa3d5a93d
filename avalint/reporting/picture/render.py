"""A model (and its findings) -> an RGBA picture: tessellate, rasterize, shade, mark, label.

Shading is Lambert and two-sided (a patch seen from its back is lit like its
front, so AVA213's flipped patches still show), with a light off the view axis.
A pixel's color is the patch's base color (red, green, blue of its attributes,
R15) times its texture's RGB where it has one, times the light. Patches named
by findings are tinted by severity, edges and vertices named by findings are
drawn over the surface, and a legend lists what was marked and what could not
be drawn. Everything is numpy; Pillow only supplies the legend's font and
writes the PNG, without metadata, so the same input gives the same bytes.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from avalint.analysis.registry import decode_failures
from avalint.core.diagnostics import Diagnostic, Severity
from avalint.format.model import Model, TextureError
from avalint.format.surface import triangles
from avalint.reporting.picture.marks import COLORS, Mark, Marks, legend_entries, marks_from
from avalint.reporting.picture.raster import Camera, Frame, Viewport
from avalint.reporting.picture.tessellate import Grids, control_grids, edge_curves, resolution_for, surface
from avalint.reporting.picture.viewpoint import Choice, choose

VIEWS = {
    "iso": (45.0, 35.264),
    "front": (0.0, 0.0),
    "back": (180.0, 0.0),
    "left": (-90.0, 0.0),
    "right": (90.0, 0.0),
    "top": (0.0, 90.0),
    "bottom": (0.0, -90.0),
}
AMBIENT, DIFFUSE = 0.35, 0.65
LIFT = 0.08  # a black base color is drawn this far up from black, so its shading still shows
STRIPE, BACK_SHADE = 4, 0.8  # back faces: diagonal stripes this many pixels wide, this much darker
BACK_NOTE = "striped: seen from behind"
UNDRAWN_SHOWN = 4  # codes named in the legend's line of findings not drawn
SEPARATOR = (200, 200, 200, 255)  # between the views of a sheet
DAMAGE_BORDER, DAMAGE_DASH = 4, 12  # the dashed frame of a damaged file's picture, in pixels
TINT = 0.65  # how much of a tinted patch's color is its severity's
UNKNOWN_COLOR = (0.6, 0.6, 0.6)  # base color of a patch whose color attributes are not finite (AVA401)
CHUNK_POINTS = 1 << 18  # surface points tessellated at once
MAX_QUADS = 1 << 22  # quads drawn at most, whatever --resolution asks
EDGE_RADIUS, DOT_RADIUS = 1.2, 3.5
MAX_SIDE = 4096


@dataclass(frozen=True)
class View:
    """How to draw: picture size, viewing direction (degrees; None: chosen for the model, see
    ``viewpoint``), grid points per patch side (None: chosen from the patch count), textures and
    finding marks on or off, the background (None: transparent; else RGB 0–255), the legend on or
    off, and whether a chosen direction may become a sheet of views."""

    width: int = 800
    height: int = 800
    azimuth: float | None = None
    elevation: float | None = None
    resolution: int | None = None
    textures: bool = True
    findings: bool = True
    background: tuple[int, int, int] | None = None
    legend: bool = True
    sheet: bool = True


@dataclass
class Picture:
    """``pixels`` (height, width, 4) uint8 RGBA; what was drawn and what was left out; the
    directions drawn and, when they were chosen for the model, the choice."""

    pixels: np.ndarray
    patches: int
    drawn: int
    left_out: int
    resolution: int
    notes: list[str] = field(default_factory=list)
    views: tuple[tuple[float, float], ...] = ()
    choice: Choice | None = None
    legend: list[str] = field(default_factory=list)

    def png(self) -> bytes:
        return png_bytes(self.pixels)


def png_bytes(pixels: np.ndarray) -> bytes:
    """RGBA pixels as PNG bytes: Pillow's encoder, fixed settings, no metadata (deterministic)."""
    # Imported here for start-up time: only this path needs it.
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels, np.uint8), "RGBA").save(buffer, "PNG", compress_level=6)
    return buffer.getvalue()


@dataclass
class _Scene:
    """What every view of one picture draws."""

    model: Model
    grids: Grids
    tinted: list[Mark]
    edges: list[Mark]
    dots: list[Mark]
    positions: np.ndarray
    resolution: int
    view: View


def render(model: Model, diagnostics: Sequence[Diagnostic] = (), view: View = View(),
           damage: str | None = None) -> Picture:
    """Draw ``model`` with the findings in ``diagnostics`` marked (when ``view.findings``); ``damage``,
    when given, says the model is what could be kept of a damaged file: it is noted in the legend
    and the picture gets a dashed frame."""
    patches = model.patches
    grids = control_grids(model.vertices, patches.corners, patches.controls)
    marks = marks_from(list(diagnostics)) if view.findings else Marks()
    drawable = np.zeros(len(patches), bool)
    drawable[grids.index] = True
    tinted = _on_drawn(marks.patches, drawable)
    edges = _on_drawn(marks.edges, drawable)
    dots = _drawable_dots(model.vertices, marks.vertices)
    entries = legend_entries([*tinted, *edges, *dots], marks.names)
    undrawn = _undrawn(diagnostics, [*tinted, *edges, *dots], model, damage) if view.findings else []
    notes = ([damage] if damage else []) + _notes(model, grids) + undrawn
    resolution = resolution_for(len(grids.index))
    if view.resolution:
        # A chosen resolution is honoured up to MAX_QUADS quads in all, so no file makes it hang.
        most = int(np.sqrt(MAX_QUADS / max(len(grids.index), 1))) + 1
        resolution = max(2, min(view.resolution, most))
    positions = np.array([model.vertices[m.vertex] for m in dots], np.float64).reshape(-1, 3)
    scene = _Scene(model, grids, tinted, edges, dots, positions, resolution, view)
    angles, choice = _angles(scene)
    pixels, back = _compose(scene, angles, entries, notes)
    if back and view.legend:  # the legend says what the stripes are: one line more, so drawn again
        notes.append(BACK_NOTE)
        pixels, _ = _compose(scene, angles, entries, notes)
    if damage:
        _dashed_frame(pixels)
    legend = [text for _, text in entries] + notes
    return Picture(pixels, len(patches), len(grids.index), grids.left_out, resolution,
                   [n for n in notes if n != BACK_NOTE], tuple(angles), choice, legend)


def _angles(scene: _Scene) -> tuple[tuple[tuple[float, float], ...], Choice | None]:
    """The directions to draw: those chosen for the model unless the view gives one (a missing
    angle of the two is the isometric view's)."""
    view = scene.view
    if view.azimuth is None and view.elevation is None:
        choice = _choose(scene)
        return (choice.views if view.sheet else choice.views[:1]), choice
    azimuth, elevation = VIEWS["iso"]
    return ((azimuth if view.azimuth is None else view.azimuth,
             elevation if view.elevation is None else view.elevation),), None


def _choose(scene: _Scene) -> Choice:
    """The directions that show what the picture is about: the patches its findings name, else
    the textured patches, else the whole surface."""
    named = sorted({m.patch for m in (*scene.tinted, *scene.edges) if m.patch is not None})
    if named:
        return choose(scene.grids, "findings", np.array(named, np.int64))
    textures = scene.model.patches.textures
    textured = np.array(sorted(i for i, t in textures.items() if t.has_pixels), np.int64)
    textured = textured[np.isin(textured, scene.grids.index)] if scene.view.textures else textured[:0]
    if len(textured):
        return choose(scene.grids, "textures", textured)
    return choose(scene.grids, "surface", scene.grids.index)


def _compose(scene: _Scene, angles, entries, notes: list[str]) -> tuple[np.ndarray, bool]:
    """One picture of ``angles`` (a sheet when several) with its legend; whether a back face shows."""
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting.picture.legend import draw_legend, legend_height, line_height, write_text

    view = scene.view
    lines = len(entries) + len(notes)
    top = legend_height(lines, view.height, view.width) if view.legend and lines else 0
    if len(angles) == 1:
        pixels, back = _draw(scene, angles[0], view.width, view.height, top)
    else:
        columns = 2
        rows = (len(angles) + 1) // 2
        if len(angles) == 2 and view.height > view.width:
            columns, rows = 1, 2
        top = min(top, view.height // 2)
        cell_w, cell_h = view.width // columns, (view.height - top) // rows
        pixels = np.zeros((view.height, view.width, 4), np.uint8)
        if view.background is not None:
            pixels[...] = (*view.background, 255)
        back = False
        size = max(9, min(cell_w, cell_h) // 16)
        for k, (azimuth, elevation) in enumerate(angles):
            x, y = (k % columns) * cell_w, top + (k // columns) * cell_h
            cell, seen = _draw(scene, (azimuth, elevation), cell_w, cell_h, 0)
            back |= seen
            pixels[y:y + cell_h, x:x + cell_w] = cell
            pixels[y:y + cell_h, x:x + 1] = pixels[y:y + 1, x:x + cell_w] = SEPARATOR
            write_text(pixels, x + 4, y + cell_h - line_height(size) - 2, view_label(azimuth, elevation), size)
    if top:
        draw_legend(pixels, entries, notes)
    return pixels, back


def view_label(azimuth: float, elevation: float) -> str:
    """The name of a direction when it has one, else its angles."""
    for name, angles in VIEWS.items():
        if np.allclose(angles, (azimuth % 360 if azimuth % 360 <= 180 else azimuth % 360 - 360, elevation),
                       atol=0.05):
            return name
    return f"az {azimuth:g}°, el {elevation:.0f}°"


def _draw(scene: _Scene, angles: tuple[float, float], width: int, height: int, top: int) -> tuple[np.ndarray, bool]:
    """The RGBA pixels of one view, ``top`` rows kept for the legend; whether a back face shows."""
    camera = Camera.looking(*angles)
    pieces = _tessellate(scene.grids, scene.resolution, camera)
    viewport = _fit([camera.project(scene.positions), *(view_points for _, view_points, _ in pieces)],
                    width, height, top)
    frame = Frame(width, height)
    _draw_surface(frame, pieces, scene.resolution, camera, viewport)
    del pieces
    rgb, alpha, back = _shade(frame, scene.model, camera, scene.tinted, scene.view)
    _draw_edges(rgb, alpha, scene.grids, scene.edges, camera, viewport)
    _draw_dots(rgb, alpha, scene.dots, scene.positions, camera, viewport)
    return np.dstack([np.round(np.clip(rgb, 0, 1) * 255), alpha * 255]).astype(np.uint8), back


def _dashed_frame(pixels: np.ndarray) -> None:
    """A dashed border in the error color: the picture is of what could be kept of a damaged file."""
    height, width = pixels.shape[:2]
    red = (*np.round(np.array(COLORS[Severity.ERROR]) * 255).astype(int), 255)
    white = (255, 255, 255, 255)
    for edge, length in ((np.s_[:DAMAGE_BORDER, :], width), (np.s_[-DAMAGE_BORDER:, :], width),
                         (np.s_[:, :DAMAGE_BORDER], height), (np.s_[:, -DAMAGE_BORDER:], height)):
        dash = (np.arange(length) // DAMAGE_DASH) % 2 == 0
        region = pixels[edge]
        along = region if region.shape[1] == length and region.shape[0] == DAMAGE_BORDER else region.transpose(1, 0, 2)
        along[:, dash] = red
        along[:, ~dash] = white


def _on_drawn(marks: list[Mark], drawable: np.ndarray) -> list[Mark]:
    """The marks on patches that are drawn."""
    return [m for m in marks if m.patch is not None and m.patch < len(drawable) and drawable[m.patch]]


def _drawable_dots(vertices: np.ndarray, marks: list[Mark]) -> list[Mark]:
    """The vertex marks of existing vertices at finite positions."""
    return [
        m for m in marks if m.vertex is not None and m.vertex < len(vertices) and np.isfinite(vertices[m.vertex]).all()
    ]


def _undrawn(diagnostics: Sequence[Diagnostic], drawn: list[Mark], model: Model, damage: str | None) -> list[str]:
    """One line naming the findings nothing in the picture stands for (bones, the header …), so the
    legend accounts for every finding; decoding failures have their own note (or the damage's)."""
    marked = {m.finding for m in drawn}
    stopped = {a.code for a in model.decode_failures} | (decode_failures() if damage else frozenset())
    counts: dict[str, int] = {}
    for k, d in enumerate(diagnostics):
        if k not in marked and d.code not in stopped:
            counts[d.code] = counts.get(d.code, 0) + 1
    if not counts:
        return []
    listed = [f"{code} ({n})" for code, n in sorted(counts.items())]
    shown = listed[:UNDRAWN_SHOWN] + ([f"{len(listed) - UNDRAWN_SHOWN} more"] if len(listed) > UNDRAWN_SHOWN else [])
    return ["not on the surface: " + ", ".join(shown)]


def _notes(model: Model, grids: Grids) -> list[str]:
    notes = []
    stopped = sorted({a.code for a in model.decode_failures})
    if stopped:
        notes.append(f"not fully decoded ({', '.join(stopped)}): showing what was read")
    if grids.left_out:
        notes.append(f"{grids.left_out} of {len(model.patches)} patches left out "
                     "(non-finite or beyond 1e30, or corners out of range)")
    if not len(grids.index):
        notes.append("no patch to draw")
    return notes


def _tessellate(grids: Grids, n: int, camera: Camera) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The surface in batches: (patch numbers, (n², k, 3) points in view space, (n², k, 3) unit normals)."""
    chunk = max(1, CHUNK_POINTS // (n * n))
    pieces = []
    for start in range(0, len(grids.index), chunk):
        points, normals = surface(grids.points[:, start:start + chunk], n)
        pieces.append((grids.index[start:start + chunk], camera.project(points), normals.astype(np.float32)))
    return pieces


def _fit(views: list[np.ndarray], width: int, height: int, top: int) -> Viewport:
    """The viewport that shows every point of the surface (a patch lies within its tessellation's
    reach, so this fits the picture to what is drawn) and the marked vertices."""
    lows = [v.reshape(-1, 3).min(axis=0) for v in views if v.size]
    highs = [v.reshape(-1, 3).max(axis=0) for v in views if v.size]
    if not lows:
        return Viewport.fitting(np.zeros(0), np.zeros(0), width, height, top=top)
    low, high = np.min(lows, axis=0), np.max(highs, axis=0)
    return Viewport.fitting(np.array([low[0], high[0]]), np.array([low[1], high[1]]), width, height, top=top)


def _draw_surface(frame: Frame, pieces, n: int, camera: Camera, viewport: Viewport) -> None:
    local = triangles(n)
    steps = np.linspace(0.0, 1.0, n)
    v, u = np.meshgrid(steps, steps, indexing="ij")
    uv = np.stack([u.ravel(), v.ravel()], axis=1)[local]  # (T0, 3, 2)
    for index, view_points, normals in pieces:
        count = len(index)
        # Triangle t0 of patch k is row t0 · count + k.
        screen = _corners(viewport.pixels(view_points), local)
        normals = _corners(normals, local)
        flat = (normals == 0).all(axis=2).any(axis=1)
        if flat.any():
            normals[flat] = camera.unproject(_face_normals(_corners(view_points, local)[flat]))[:, None, :]
        frame.draw(screen, np.repeat(uv, count, axis=0), normals, np.tile(index, len(local)))


def _corners(values: np.ndarray, local: np.ndarray) -> np.ndarray:
    """(n², K, c) per-point values -> (T0 · K, 3, c) per triangle corner."""
    gathered = values[local]  # (T0, 3, K, c)
    return gathered.transpose(0, 2, 1, 3).reshape(-1, 3, values.shape[-1])


def _face_normals(corners: np.ndarray) -> np.ndarray:
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(face, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(length > 0, face / length, 0.0)


def _base_colors(model: Model) -> np.ndarray:
    """(P, 3) RGB in 0–1 from the attributes, stored blue first (R7, R15)."""
    colors = model.patches.attributes[:, [2, 1, 0]].astype(np.float64)
    unknown = ~np.isfinite(colors).all(axis=1)
    colors[unknown] = UNKNOWN_COLOR
    return np.clip(colors, 0.0, 1.0)


def _shade(frame: Frame, model: Model, camera: Camera, tinted: list[Mark],
           view: View) -> tuple[np.ndarray, np.ndarray, bool]:
    """(H, W, 3) colors and (H, W) alpha of the surface over the background, and whether a back face
    shows. Lighting is two-sided: a pixel seen from the back of its patch is lit by the flipped
    normal, and striped when findings are marked; an ambient term and a lifted base color keep every
    face off pure black."""
    covered = np.flatnonzero(frame.patch >= 0)
    patch = frame.patch[covered]
    normal = frame.normal[covered].astype(np.float64)
    length = np.linalg.norm(normal, axis=1)
    back = normal @ camera.toward < 0
    normal[back] *= -1
    with np.errstate(invalid="ignore", divide="ignore"):
        facing = np.where(length > 0, np.clip(normal @ camera.light / np.where(length > 0, length, 1), 0, 1), 0.0)
    light = AMBIENT + DIFFUSE * facing
    color = _base_colors(model)[patch]
    if view.textures:
        _apply_textures(color, patch, frame.uv[covered], model)
    color = LIFT + (1 - LIFT) * color
    color *= light[:, None]
    worst: dict[int, Severity] = {}
    for mark in tinted:
        if mark.patch is not None and (mark.patch not in worst or worst[mark.patch].rank < mark.severity.rank):
            worst[mark.patch] = mark.severity
    for severity in (Severity.INFO, Severity.WARNING, Severity.ERROR):
        named = [p for p, s in worst.items() if s is severity]
        if named:
            hit = np.isin(patch, named)
            color[hit] = (1 - TINT) * color[hit] + TINT * np.array(COLORS[severity]) * light[hit, None]
    if not view.findings:  # a plain picture: both sides alike
        back[:] = False
    row, column = np.divmod(covered, frame.width)
    striped = back & (((row + column) // STRIPE) % 2 == 0)
    color[striped] *= BACK_SHADE
    size = frame.width * frame.height
    background = np.zeros(3) if view.background is None else np.array(view.background) / 255
    rgb = np.tile(background, (size, 1))
    rgb[covered] = color
    alpha = np.full(size, 0.0 if view.background is None else 1.0)
    alpha[covered] = 1.0
    return rgb.reshape(frame.height, frame.width, 3), alpha.reshape(frame.height, frame.width), bool(back.any())


def _apply_textures(color: np.ndarray, patch: np.ndarray, uv: np.ndarray, model: Model) -> None:
    """Multiply by the texture's RGB at (u, v): column ⌊u·width⌋, row ⌊v·height⌋, clamped (R15)."""
    textures = model.patches.textures
    textured = np.array(sorted(i for i, t in textures.items() if t.has_pixels), np.int64)
    if not textured.size:
        return
    pixels = np.flatnonzero(np.isin(patch, textured))
    if not pixels.size:
        return
    pixels = pixels[np.argsort(patch[pixels], kind="stable")]
    owners, starts = np.unique(patch[pixels], return_index=True)
    for owner, group in zip(owners.tolist(), np.split(pixels, starts[1:]), strict=True):
        texture = textures[owner]
        try:
            image = texture.pixels
        except TextureError:
            continue
        column = np.clip((uv[group, 0] * texture.width).astype(np.int64), 0, texture.width - 1)
        row = np.clip((uv[group, 1] * texture.height).astype(np.int64), 0, texture.height - 1)
        color[group] *= image[row, column, :3] / 255.0
        del image
        texture.release_pixels()  # one decoded texture at a time, whatever the file holds


def _stamp(rgb: np.ndarray, alpha: np.ndarray, x: np.ndarray, y: np.ndarray, radius: float, color) -> None:
    """Fill discs of ``radius`` pixels centred on (x, y)."""
    reach = int(np.ceil(radius))
    dy, dx = np.mgrid[-reach:reach + 1, -reach:reach + 1]
    disc = dx**2 + dy**2 <= radius**2
    dx, dy = dx[disc], dy[disc]
    height, width = alpha.shape
    far = 4 * (width + height)  # keeps the int conversion in range; such points are off the picture anyway
    cx = np.floor(np.clip(x, -far, far)).astype(np.int64)
    cy = np.floor(np.clip(y, -far, far)).astype(np.int64)
    px, py = (cx[:, None] + dx).ravel(), (cy[:, None] + dy).ravel()
    inside = (px >= 0) & (px < width) & (py >= 0) & (py < height)
    rgb[py[inside], px[inside]] = color
    alpha[py[inside], px[inside]] = 1.0


def _draw_edges(rgb, alpha, grids: Grids, marks: list[Mark], camera: Camera, viewport: Viewport) -> None:
    """The boundary curves of drawable patches named by edge findings, worst severity on top."""
    limit = 2 * (viewport.width + viewport.height)
    for severity in (Severity.INFO, Severity.WARNING, Severity.ERROR):
        edges = np.array([(m.patch, m.side) for m in marks if m.severity is severity], np.int64).reshape(-1, 2)
        if not len(edges):
            continue
        columns = np.searchsorted(grids.index, edges[:, 0])
        curve = viewport.pixels(camera.project(edge_curves(grids.points, columns, edges[:, 1])))
        x, y = curve[..., 0], curve[..., 1]
        x0, y0, x1, y1 = x[:, :-1].ravel(), y[:, :-1].ravel(), x[:, 1:].ravel(), y[:, 1:].ravel()
        steps = np.clip(np.ceil(np.hypot(x1 - x0, y1 - y0) * 2), 1, limit).astype(np.int64) + 1
        segment = np.repeat(np.arange(len(x0)), steps)
        t = (np.arange(steps.sum()) - np.repeat(np.cumsum(steps) - steps, steps)) / (steps[segment] - 1).clip(1)
        px = x0[segment] + t * (x1 - x0)[segment]
        py = y0[segment] + t * (y1 - y0)[segment]
        _stamp(rgb, alpha, px, py, EDGE_RADIUS, COLORS[severity])


def _draw_dots(rgb, alpha, dots: list[Mark], positions: np.ndarray, camera: Camera, viewport: Viewport) -> None:
    screen = viewport.pixels(camera.project(positions))
    x, y = screen[:, 0], screen[:, 1]
    for severity in (Severity.INFO, Severity.WARNING, Severity.ERROR):
        chosen = np.array([m.severity is severity for m in dots], bool)
        if chosen.any():
            _stamp(rgb, alpha, x[chosen], y[chosen], DOT_RADIUS + 1, (0.0, 0.0, 0.0))
            _stamp(rgb, alpha, x[chosen], y[chosen], DOT_RADIUS, COLORS[severity])

"""Where to look from: the direction that shows the patches a picture is about.

The patches a picture is about are those its findings name (tinted patches and
the patches of marked edges), else the textured patches, else every patch. Each
candidate direction (the eight corners of a cube around the model, its six
faces, its twelve edges, in that order) is drawn into a small probe frame at
one fixed scale, so that what each shows can be compared: a patch counts as
shown when at least ``MIN_PIXELS`` of its pixels win the depth test (or half the
most it gets from any direction, for a patch smaller than that), a pixel seen
from the patch's back counting half. A big model is probed through a sample
of its patches (every target first), so the probe's cost is bounded. The best direction shows the most of the
patches, then scores best: their pixels, and half as much for the pixels of
the rest of the model, so that a patch is shown face on where that is clearly
best but in its setting where that costs little (a later direction must beat an
earlier one by a margin, so that of two mirror images the first in order wins).
When it does not show every patch that some direction shows, more directions
are added, each showing the most of what is still unseen, up to ``MAX_VIEWS``,
and the picture becomes a sheet of views.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from avalint.format.surface import triangles
from avalint.reporting.picture.raster import Camera, Frame, Viewport
from avalint.reporting.picture.tessellate import Grids, surface

CORNER = math.degrees(math.atan(1 / math.sqrt(2)))  # 35.264°: the elevation of a cube's corner
CANDIDATES: tuple[tuple[float, float], ...] = (
    *((azimuth, CORNER) for azimuth in (45.0, 135.0, 225.0, 315.0)),
    *((azimuth, -CORNER) for azimuth in (45.0, 135.0, 225.0, 315.0)),
    (0.0, 0.0), (180.0, 0.0), (270.0, 0.0), (90.0, 0.0), (0.0, 90.0), (0.0, -90.0),
    *((azimuth, 0.0) for azimuth in (45.0, 135.0, 225.0, 315.0)),
    *((azimuth, elevation) for elevation in (45.0, -45.0) for azimuth in (0.0, 90.0, 180.0, 270.0)),
)
PROBE = 96  # pixels on a side of the probe frame
MIN_PIXELS = 4  # probe pixels (front-facing; back-facing count half) for a patch to count as shown
MARGIN = 1.05  # a later direction needs this many times the score to beat an earlier one showing as many
CONTEXT = 0.5  # what a pixel of the other patches adds to a direction's score, a target's adding 1
MAX_VIEWS = 4  # views on a sheet
PROBE_TRIANGLES = 1 << 13  # triangles drawn per probe at most: a coarser tessellation for bigger models
MAX_PROBED = PROBE_TRIANGLES // 2  # patches drawn into the probe frames (every target, when they fit)


@dataclass(frozen=True)
class Choice:
    """The directions chosen (azimuth, elevation in degrees), the patches each shows, what it was
    about (``subject``: "findings", "textures" or "surface") and how many patches that is."""

    views: tuple[tuple[float, float], ...]
    shown: tuple[frozenset[int], ...]
    subject: str
    patches: int

    def describe(self) -> str:
        """One line for ``-v``: the directions and what they show."""
        seen = len(frozenset().union(*self.shown)) if self.shown else 0
        angles = "; ".join(f"azimuth {a:g}°, elevation {e:.1f}°" for a, e in self.views)
        kind = "view" if len(self.views) == 1 else f"sheet of {len(self.views)} views"
        if not self.patches:
            return f"{kind} ({angles}): no patch to draw"
        if self.subject == "surface":
            return f"{kind} ({angles}): the direction that shows the most of the surface"
        what = "the findings are about" if self.subject == "findings" else "with a texture"
        patches = "patch" if self.patches == 1 else "patches"
        return f"{kind} ({angles}): shows {seen} of the {self.patches} {patches} {what}"


def choose(grids: Grids, subject: str, targets: np.ndarray) -> Choice:
    """The views for ``targets`` (patch numbers, all drawable) of ``grids``, found by probing."""
    targets = np.sort(np.asarray(targets, np.int64))
    targets = targets[np.concatenate([[True], targets[1:] != targets[:-1]])] if len(targets) else targets
    if not len(grids.index) or not len(targets):
        return Choice((CANDIDATES[0],), (frozenset(),), subject, int(len(targets)))
    total = len(targets)
    grids = _sample(grids, targets)
    targets = targets[np.isin(targets, grids.index)]
    counts, rest = _probe(grids, targets)  # weighted pixels: (candidates, targets) and (candidates,)
    # Shown: MIN_PIXELS, or half of what the patch ever gets when it is smaller than that everywhere.
    shown = counts >= np.minimum(2 * MIN_PIXELS, np.maximum(counts.max(axis=0) / 2, 1))
    views = [_pick(shown.sum(axis=1), np.where(shown, counts, 0).sum(axis=1) + CONTEXT * rest)]
    seen = shown[views[0]].copy()
    reachable = shown.any(axis=0)
    while subject != "surface" and len(views) < MAX_VIEWS and (reachable & ~seen).any():
        new = shown & ~seen
        best = _pick(new.sum(axis=1), np.where(new, counts, 0).sum(axis=1) + CONTEXT * rest)
        views.append(best)
        seen |= shown[best]
    return Choice(
        tuple(CANDIDATES[k] for k in views),
        tuple(frozenset(targets[shown[k]].tolist()) for k in views),
        subject, total,
    )


def _pick(many: np.ndarray, pixels: np.ndarray) -> int:
    """The candidate showing the most targets, then the most pixels: a later candidate must beat an
    earlier one showing as many by ``MARGIN`` on pixels."""
    best = 0
    for k in range(1, len(many)):
        if many[k] > many[best] or (many[k] == many[best] and pixels[k] > MARGIN * pixels[best]):
            best = k
    return best


def _probe(grids: Grids, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Twice the front-facing plus the back-facing pixels: (candidates, targets) of each target, and
    (candidates,) of all the other patches together."""
    n = 2 if 2 * 9 * len(grids.index) > PROBE_TRIANGLES else 4  # 2 or 18 triangles a patch
    points, normals = surface(grids.points, n)  # (n², K, 3)
    local = triangles(n)
    flat_points = points[local].transpose(0, 2, 1, 3).reshape(-1, 3, 3)  # (T0 · K, 3, 3)
    flat_normals = normals[local].transpose(0, 2, 1, 3).reshape(-1, 3, 3).astype(np.float32)
    patch = np.tile(grids.index, len(local))
    low, high = points.reshape(-1, 3).min(axis=0), points.reshape(-1, 3).max(axis=0)
    centre, radius = (low + high) / 2, max(float(np.linalg.norm(high - low)) / 2, 1e-30)
    scale = 0.95 * (PROBE / 2) / radius
    if not math.isfinite(scale):
        scale = 1.0
    uv = np.zeros((len(patch), 3, 2), np.float32)
    position = np.searchsorted(targets, np.clip(patch, 0, None))
    column = np.where((position < len(targets)) & (targets[np.minimum(position, len(targets) - 1)] == patch),
                      position, -1)
    counts = np.zeros((len(CANDIDATES), len(targets)), np.int64)
    rest = np.zeros(len(CANDIDATES), np.int64)
    for k, (azimuth, elevation) in enumerate(CANDIDATES):
        camera = Camera.looking(azimuth, elevation)
        middle = camera.project(centre)
        viewport = Viewport(PROBE, PROBE, float(middle[0]), float(middle[1]), scale)
        frame = Frame(PROBE, PROBE)
        frame.draw(viewport.pixels(camera.project(flat_points)), uv, flat_normals, np.arange(len(patch)))
        won = frame.patch[frame.patch >= 0]  # triangle numbers
        hit = column[won]
        front = frame.normal[frame.patch >= 0] @ camera.toward.astype(np.float32) >= 0
        weight = np.where(front, 2, 1)
        keep = hit >= 0
        np.add.at(counts[k], hit[keep], weight[keep])
        rest[k] = int(weight[~keep].sum())
    return counts, rest


def _sample(grids: Grids, targets: np.ndarray) -> Grids:
    """At most ``MAX_PROBED`` patches: every target, and others evenly spread as what may hide them."""
    if len(grids.index) <= MAX_PROBED:
        return grids
    wanted = np.isin(grids.index, targets)
    chosen, others = _spread(np.flatnonzero(wanted), MAX_PROBED), np.flatnonzero(~wanted)
    keep = np.sort(np.concatenate([chosen, _spread(others, MAX_PROBED - len(chosen))]))
    return Grids(grids.index[keep], grids.points[:, keep], grids.left_out)


def _spread(values: np.ndarray, most: int) -> np.ndarray:
    """At most ``most`` of ``values``, evenly spaced."""
    if len(values) <= most:
        return values
    return values[np.linspace(0, len(values) - 1, most).astype(np.int64)] if most > 0 else values[:0]

"""Triangles -> a z-buffered frame of (patch, u, v, normal) per pixel, with numpy alone.

The projection is orthographic. Each triangle is cut into one span of pixels
per row, from its barycentric weights as linear functions of the position (a
pixel centre is inside when every weight is ≥ 0, either winding: shading is
two-sided); the spans' pixels go through the depth test in batches of at most
``BATCH``. The nearest wins, and a tie goes to the earlier triangle, so the
same input always gives the same frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BATCH = 1 << 21  # candidate pixels handled at once
INSIDE = -1e-9  # barycentric slack, so pixels on a shared edge are never lost to rounding


@dataclass(frozen=True)
class Camera:
    """Unit vectors: ``right`` and ``up`` span the picture, ``toward`` points at the viewer."""

    right: np.ndarray
    up: np.ndarray
    toward: np.ndarray

    @classmethod
    def looking(cls, azimuth: float, elevation: float) -> Camera:
        """Azimuth 0, elevation 0 looks along −z with +y up and +x to the right (the front view);
        azimuth turns the viewer about +y towards +x, elevation raises it towards +y."""
        a, e = math.radians(azimuth), math.radians(elevation)
        toward = np.array([math.sin(a) * math.cos(e), math.sin(e), math.cos(a) * math.cos(e)])
        right = np.array([math.cos(a), 0.0, -math.sin(a)])
        return cls(right, np.cross(toward, right), toward)

    @property
    def light(self) -> np.ndarray:
        """From above left of the viewer: off the view axis, so faces of a cube shade apart."""
        light = -0.25 * self.right + 0.45 * self.up + self.toward
        return light / np.linalg.norm(light)

    def unproject(self, vectors: np.ndarray) -> np.ndarray:
        """(…, 3) view-space vectors back to world space (the basis is orthonormal)."""
        return np.einsum("...j,ij->...i", vectors, np.stack([self.right, self.up, self.toward], axis=1))

    def project(self, points: np.ndarray) -> np.ndarray:
        """(…, 3) world points -> (…, 3) of (right, up, toward the viewer)."""
        # einsum, not BLAS: a threaded BLAS on a busy machine is many times slower for 3 × 3.
        return np.einsum("...i,ij->...j", points, np.stack([self.right, self.up, self.toward], axis=1))


@dataclass(frozen=True)
class Viewport:
    """World (right, up) -> pixel (x right, y down): ``scale`` pixels per unit about a centre."""

    width: int
    height: int
    centre_x: float
    centre_y: float
    scale: float
    top: int = 0  # rows kept free above the drawing (for the legend)

    @classmethod
    def fitting(cls, xs: np.ndarray, ys: np.ndarray, width: int, height: int, margin: float = 0.06,
                top: int = 0) -> Viewport:
        """The viewport showing every point (xs, ys), with a margin, in the rows below ``top``."""
        top = min(top, height // 2)
        if xs.size == 0:
            return cls(width, height, 0.0, 0.0, 1.0, top)
        low_x, high_x, low_y, high_y = float(xs.min()), float(xs.max()), float(ys.min()), float(ys.max())
        span_x, span_y = high_x - low_x, high_y - low_y
        scale = min(
            width * (1 - 2 * margin) / span_x if span_x > 0 else math.inf,
            (height - top) * (1 - 2 * margin) / span_y if span_y > 0 else math.inf,
        )
        if not math.isfinite(scale):  # a single point, or a sheet seen edge on
            scale = 1.0
        return cls(width, height, (low_x + high_x) / 2, (low_y + high_y) / 2, scale, top)

    def pixels(self, view: np.ndarray) -> np.ndarray:
        """(…, 3) projected points -> (…, 3) of (pixel x, pixel y, depth)."""
        x = (view[..., 0] - self.centre_x) * self.scale + self.width / 2
        y = self.top + (self.height - self.top) / 2 - (view[..., 1] - self.centre_y) * self.scale
        return np.stack([x, y, view[..., 2]], axis=-1)


class Frame:
    """Per pixel, flattened row-major: nearest depth, patch number (−1: background), u, v, unit normal."""

    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height
        size = width * height
        self.depth = np.full(size, -np.inf)
        self.patch = np.full(size, -1, np.int64)
        self.uv = np.zeros((size, 2), np.float32)
        self.normal = np.zeros((size, 3), np.float32)

    def draw(self, screen: np.ndarray, uv: np.ndarray, normal: np.ndarray, patch: np.ndarray) -> None:
        """Triangles: ``screen`` (T, 3, 3) pixel x, y and depth towards the viewer of each corner,
        ``uv`` (T, 3, 2), ``normal`` (T, 3, 3) unit corner normals, ``patch`` (T,) patch numbers."""
        x, y, depth = screen[..., 0], screen[..., 1], screen[..., 2]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            planes = _Planes.of(x, y, depth)
        row0 = np.clip(np.ceil(y.min(axis=1) - 0.5), 0, self.height)
        row1 = np.clip(np.floor(y.max(axis=1) - 0.5), -1, self.height - 1)
        col0 = np.clip(np.ceil(x.min(axis=1) - 0.5), 0, self.width)
        col1 = np.clip(np.floor(x.max(axis=1) - 0.5), -1, self.width - 1)
        keep = np.flatnonzero(planes.valid & (row1 >= row0) & (col1 >= col0))
        if keep.size == 0:
            return
        rows = (row1[keep] - row0[keep] + 1).astype(np.int64)
        owner = np.repeat(keep, rows)
        row = row0[owner].astype(np.int64) + np.arange(len(owner)) - np.repeat(np.cumsum(rows) - rows, rows)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            first, last = planes.span(owner, row + 0.5)
        first = np.maximum(first, col0[owner]).astype(np.int64)
        last = np.minimum(last, col1[owner]).astype(np.int64)
        count = np.maximum(last - first + 1, 0)
        spans = np.flatnonzero(count)
        owner, row, first, count = owner[spans], row[spans], first[spans], count[spans]
        ends = np.cumsum(count)
        start = 0
        while start < len(ends):
            before = ends[start - 1] if start else 0
            stop = max(int(np.searchsorted(ends, before + BATCH, side="right")), start + 1)
            part = slice(start, stop)
            self._fill(planes, owner[part], row[part], first[part], count[part], uv, normal, patch)
            start = stop

    def _fill(self, planes: _Planes, owner, row, first, count, uv, normal, patch) -> None:
        """Depth-test the pixels of these spans (``count`` pixels from column ``first`` of ``row``)."""
        span = np.repeat(np.arange(len(owner)), count)
        column = first[span] + np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
        t = owner[span]
        px, py = column + 0.5, row[span] + 0.5
        z = planes.depth(t, px, py)
        pixel = row[span] * self.width + column
        before = self.depth[pixel]
        np.maximum.at(self.depth, pixel, z)
        won = np.flatnonzero((z > before) & (z >= self.depth[pixel]))
        # Ties within the batch go to the earliest triangle, so the frame is deterministic.
        _, keep = np.unique(pixel[won], return_index=True)
        won = won[keep]
        t, pixel = t[won], pixel[won]
        w = planes.weights(t, px[won], py[won])
        self.patch[pixel] = patch[t]
        self.uv[pixel] = np.einsum("ij,ijk->ik", w, uv[t])
        self.normal[pixel] = np.einsum("ij,ijk->ik", w, normal[t])


@dataclass
class _Planes:
    """Per triangle, the barycentric weights and the depth as linear functions of the pixel position:
    ``w_i = a_i x + b_i y + c_i`` (rows of ``weight``, (T, 3, 3)) and ``z = a x + b y + c`` (``plane``, (T, 3))."""

    weight: np.ndarray
    plane: np.ndarray
    valid: np.ndarray

    @classmethod
    def of(cls, x: np.ndarray, y: np.ndarray, depth: np.ndarray) -> _Planes:
        area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
        weight = np.empty((len(x), 3, 3))
        for i in range(3):
            j, k = (i + 1) % 3, (i + 2) % 3
            # w_i is the signed area of (p, p_j, p_k) over the triangle's: either winding works.
            weight[:, i, 0] = (y[:, j] - y[:, k]) / area
            weight[:, i, 1] = (x[:, k] - x[:, j]) / area
            weight[:, i, 2] = (x[:, j] * y[:, k] - x[:, k] * y[:, j]) / area
        plane = np.einsum("tic,ti->tc", weight, depth)
        valid = (np.abs(area) > 1e-12) & np.isfinite(weight).all(axis=(1, 2)) & np.isfinite(plane).all(axis=1)
        return cls(weight, plane, valid)

    def span(self, t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First and last pixel column whose centre, on row centre ``y``, lies in triangle ``t``."""
        a = self.weight[t, :, 0]
        k = self.weight[t, :, 1] * y[:, None] + self.weight[t, :, 2]
        bound = (INSIDE - k) / np.where(a == 0, 1.0, a)
        low = np.where(a > 0, bound, -np.inf)
        high = np.where(a < 0, bound, np.inf)
        outside = ((a == 0) & (k < INSIDE)).any(axis=1)
        first = np.ceil(low.max(axis=1) - 0.5)
        last = np.where(outside, -np.inf, np.floor(high.min(axis=1) - 0.5))
        return np.clip(first, -1, 1 << 30), np.clip(last, -1, 1 << 30)

    def depth(self, t: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        plane = self.plane[t]
        return plane[:, 0] * x + plane[:, 1] * y + plane[:, 2]

    def weights(self, t: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        w = self.weight[t]
        return w[:, :, 0] * x[:, None] + w[:, :, 1] * y[:, None] + w[:, :, 2]

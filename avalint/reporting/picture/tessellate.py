"""Patches -> surface points, normals and (u, v), all patches at once (R15).

A patch is the bicubic Bézier patch of its 4 × 4 grid p1 … p16: u runs along a
grid row (p1 -> p4), v down a grid column (p1 -> p13). Evaluating it at n × n
parameter values is two matrix products with the Bernstein matrix, done by
``einsum`` over every patch of a batch together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from avalint.format.codec import layout as L

# R9 boundary curves as grid positions (row-major p1 … p16), in walking order.
EDGE_GRID = ((0, 1, 2, 3), (3, 7, 11, 15), (15, 14, 13, 12), (12, 8, 4, 0))
# A grid point at most this far from the origin is drawn; beyond it float32
# products overflow long before anything is visible.
MAX_COORDINATE = 1e30


def bernstein(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(len(t), 4) cubic Bernstein weights at ``t`` and their derivatives."""
    t = np.asarray(t, np.float64)[:, None]
    s = 1.0 - t
    weights = np.hstack([s**3, 3 * s * s * t, 3 * s * t * t, t**3])
    slopes = np.hstack([-3 * s * s, 3 * s * s - 6 * s * t, 6 * s * t - 3 * t * t, 3 * t * t])
    return weights, slopes


@dataclass
class Grids:
    """The drawable patches: ``index`` (K,) their patch numbers, ``points`` (16, K, 3) float64, grid
    position first (row-major p1 … p16); ``left_out`` counts the patches not drawn (a corner out of
    range or a non-finite point)."""

    index: np.ndarray
    points: np.ndarray
    left_out: int


def control_grids(vertices: np.ndarray, corners: np.ndarray, controls: np.ndarray) -> Grids:
    """Each patch's 4 × 4 grid: corners from the vertex list (R5), the rest as stored (R6)."""
    count = len(corners)
    in_range = ((corners >= 0) & (corners < len(vertices))).all(axis=1) if count else np.zeros(0, bool)
    vertex_ok = _within(vertices, axis=1)
    control_ok = _within(controls.reshape(count, 36), axis=1)
    drawable = in_range & control_ok
    drawable[drawable] = vertex_ok[corners[drawable]].all(axis=1)
    index = np.flatnonzero(drawable)
    if len(index) < count:
        corners, controls = corners[index], controls[index]
    grid = np.empty((16, len(index), 3), np.float64)
    grid[list(L.CORNER_GRID)] = vertices[corners.T]
    grid[list(L.CONTROL_GRID)] = controls.transpose(1, 0, 2)
    return Grids(index, grid, count - len(index))


def _within(values: np.ndarray, axis: int) -> np.ndarray:
    """Rows of ``values`` whose every coordinate is finite and at most ``MAX_COORDINATE`` (AVA202 fails)."""
    with np.errstate(invalid="ignore"):
        if values.size and np.abs(values.min()) <= MAX_COORDINATE and np.abs(values.max()) <= MAX_COORDINATE:
            return np.ones(len(values), bool)  # the common case: one pass over the array, no temporary
        return (np.abs(values) <= MAX_COORDINATE).all(axis=axis)


def surface(grids: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit normals (n², K, 3) of (16, K, 3) grids, at v = a // n / (n − 1) and
    u = a % n / (n − 1) for point a.

    One matrix product evaluates every patch: the tensor-product Bernstein
    weights (and those of the u and v derivatives) times the grids. A normal is
    the cross product of the two derivatives; where it vanishes (a degenerate
    corner) it is left zero, and the drawing falls back to the triangle's own.
    """
    weights, slopes = bernstein(np.linspace(0.0, 1.0, n))
    matrix = np.concatenate([
        np.einsum("ai,bj->abij", weights, weights).reshape(n * n, 16),
        np.einsum("ai,bj->abij", weights, slopes).reshape(n * n, 16),
        np.einsum("ai,bj->abij", slopes, weights).reshape(n * n, 16),
    ])
    count = grids.shape[1]
    values = np.einsum("pq,qr->pr", matrix, grids.reshape(16, count * 3)).reshape(3, n * n, count, 3)
    points, along_u, along_v = values
    normals = np.cross(along_u, along_v)
    length = np.linalg.norm(normals, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = np.where(length > 0, normals / length, 0.0)
    return points, normals


def edge_curves(grids: np.ndarray, columns: np.ndarray, sides: np.ndarray, samples: int = 17) -> np.ndarray:
    """(E, samples, 3) points along boundary curve ``sides[e]`` of grid ``columns[e]``, in walking order (R9)."""
    weights, _ = bernstein(np.linspace(0.0, 1.0, samples))
    controls = grids[np.array(EDGE_GRID)[sides].T, columns]  # (4, E, 3)
    return np.einsum("si,iec->esc", weights, controls)


def resolution_for(patches: int, budget: int = 400_000) -> int:
    """Grid points per patch side: 16 for a few patches, down to 2 (the corners) for many,
    so the quads drawn stay near ``budget`` whatever the file."""
    if patches <= 0:
        return 16
    return int(np.clip(int(np.sqrt(budget / patches)) + 1, 2, 16))

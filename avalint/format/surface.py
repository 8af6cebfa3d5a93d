"""The surface of R15, evaluated once for everything that draws or exports a model.

A patch is the bicubic Bézier patch of its 4 × 4 grid p1 … p16: u runs along a
grid row (p1 -> p4), v down a grid column (p1 -> p13). Evaluating it at n × n
parameter values u, v = i / (n − 1) is one matrix product of the tensor-product
Bernstein weights with the grids of every patch of a batch together (float64).

Given the patches' corner vertices, the boundary samples are then computed
again from the boundary curve alone (R9): each edge is walked from its lower
vertex index to its higher, ``((w0·q0 + w1·q1) + w2·q2) + w3·q3`` in that order,
so two patches that share an edge without a crack get bit-identical samples
along it whichever way each walks it (SPEC §10: a closed surface is watertight).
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
# The normal of a patch with no sample where ∂S/∂u × ∂S/∂v is non-zero (every point the same).
FLAT_NORMAL = (0.0, 0.0, 1.0)


def bernstein(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(len(t), 4) cubic Bernstein weights at ``t`` and their derivatives."""
    t = np.asarray(t, np.float64)[:, None]
    s = 1.0 - t
    weights = np.hstack([s**3, 3 * s * s * t, 3 * s * t * t, t**3])
    slopes = np.hstack([-3 * s * s, 3 * s * s - 6 * s * t, 6 * s * t - 3 * t * t, 3 * t * t])
    return weights, slopes


def parameters(n: int) -> np.ndarray:
    """The n parameter values i / (n − 1), i = 0 … n − 1 (exactly 0 and 1 at the ends)."""
    return np.arange(n, dtype=np.float64) / (n - 1)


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


def surface(grids: np.ndarray, n: int, corners: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit normals (n², K, 3) of (16, K, 3) grids, at v = a // n / (n − 1) and
    u = a % n / (n − 1) for point a (n ≥ 2): ``patch_surface``'s arrays, point first (views).

    Where ∂S/∂u × ∂S/∂v vanishes (a collapsed edge) the normal is left zero.
    """
    points, normals, _ = patch_surface(grids, n, corners)
    return points.transpose(1, 0, 2), normals.transpose(1, 0, 2)


def patch_surface(grids: np.ndarray, n: int, corners: np.ndarray | None = None,
                  fill: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points and unit normals (K, n², 3) float64 of (16, K, 3) grids, patch first, and (K, n²) where
    the normal vanished (R15, SPEC §10).

    One matrix product per patch evaluates it: the tensor-product Bernstein
    weights (and those of the u and v derivatives) times its grid. A normal is
    the unit cross product ∂S/∂u × ∂S/∂v; where that is zero it is left zero, or
    with ``fill`` taken from the nearest sample where it is not (``fill_normals``).
    With ``corners`` ((K, 4) vertex indices, R5) the boundary samples are those of
    ``edge_samples``, identical on both sides of a crack-free shared edge.
    """
    weights, slopes = bernstein(parameters(n))
    per = n * n
    matrix = np.concatenate([
        np.einsum("ai,bj->abij", weights, weights).reshape(per, 16),
        np.einsum("ai,bj->abij", weights, slopes).reshape(per, 16),
        np.einsum("ai,bj->abij", slopes, weights).reshape(per, 16),
    ])
    values = np.matmul(matrix, grids.transpose(1, 0, 2))  # (K, 3 n², 3)
    points, along_u, along_v = values[:, :per], values[:, per:2 * per], values[:, 2 * per:]
    if corners is not None:
        for side in range(4):
            points[:, boundary(n, side)] = edge_samples(grids, corners, side, weights).transpose(1, 0, 2)
    normals = np.cross(along_u, along_v)
    length = np.sqrt(np.einsum("kac,kac->ka", normals, normals))
    flat = length == 0
    with np.errstate(invalid="ignore", divide="ignore"):
        normals /= length[..., None]
    if flat.any():
        normals[flat] = 0.0
        if fill:
            fill_normals(normals, flat, n)
    return points, normals, flat


def boundary(n: int, side: int) -> np.ndarray:
    """The n point numbers (row-major, v rows of u columns) along edge ``side``, in its walking order (R9)."""
    walk = np.arange(n)
    last = n - 1
    if side == 0:  # p1 -> p4: v = 0, u rising
        return walk
    if side == 1:  # p4 -> p16: u = 1, v rising
        return walk * n + last
    if side == 2:  # p16 -> p13: v = 1, u falling
        return last * n + (last - walk)
    return (last - walk) * n  # p13 -> p1: u = 0, v falling


def edge_samples(grids: np.ndarray, corners: np.ndarray, side: int, weights: np.ndarray) -> np.ndarray:
    """(n, K, 3) samples of boundary curve ``side`` of each grid, in its walking order, computed from the
    curve's four points taken from its lower vertex index to its higher (ties: the lesser second point)."""
    points = grids[list(EDGE_GRID[side])]  # (4, K, 3)
    start, end = corners[:, L.EDGE_CORNERS[side][0]], corners[:, L.EDGE_CORNERS[side][1]]
    backwards = (start > end) | ((start == end) & _greater(points[1], points[2]))
    canonical = np.where(backwards[None, :, None], points[::-1], points)
    w = weights[:, :, None, None]  # (n, 4, 1, 1)
    curve = ((w[:, 0] * canonical[0] + w[:, 1] * canonical[1]) + w[:, 2] * canonical[2]) + w[:, 3] * canonical[3]
    return np.where(backwards[None, :, None], curve[::-1], curve)


def _greater(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(K,) whether point a sorts after point b, comparing x, then y, then z."""
    result = np.zeros(len(a), bool)
    decided = np.zeros(len(a), bool)
    for axis in range(3):
        result |= ~decided & (a[:, axis] > b[:, axis])
        decided |= a[:, axis] != b[:, axis]
    return result


def fill_normals(normals: np.ndarray, flat: np.ndarray, n: int) -> np.ndarray:
    """Give each ``flat`` sample of (K, n², 3) ``normals`` the normal of the nearest sample of its
    patch (grid distance, the first in row-major order on a tie) that is not flat (SPEC §10); a patch
    with none gets ``FLAT_NORMAL``. Works in place and returns ``normals``."""
    row, column = np.divmod(np.arange(n * n), n)
    for patch in np.flatnonzero(flat.any(axis=1)).tolist():
        missing = np.flatnonzero(flat[patch])
        present = np.flatnonzero(~flat[patch])
        if not len(present):
            normals[patch] = FLAT_NORMAL
            continue
        distance = (row[missing, None] - row[present]) ** 2 + (column[missing, None] - column[present]) ** 2
        normals[patch, missing] = normals[patch, present[np.argmin(distance, axis=1)]]
    return normals


def triangles(n: int) -> np.ndarray:
    """(2 (n − 1)², 3) indices into an n × n grid of points (row-major), two triangles per cell, each
    wound counter-clockwise in (u, v): the walk p1 -> p4 -> p16 -> p13 is the front."""
    row, col = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (row * n + col).ravel()
    b, c, d = a + 1, a + n + 1, a + n
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def edge_curves(grids: np.ndarray, columns: np.ndarray, sides: np.ndarray, samples: int = 17) -> np.ndarray:
    """(E, samples, 3) points along boundary curve ``sides[e]`` of grid ``columns[e]``, in walking order (R9)."""
    weights, _ = bernstein(parameters(samples))
    controls = grids[np.array(EDGE_GRID)[sides].T, columns]  # (4, E, 3)
    return np.einsum("si,iec->esc", weights, controls)

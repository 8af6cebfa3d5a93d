"""Export figures (SPEC §10): glTF 2.0 of a large curved grid against plain numpy doing the same arithmetic.

The anchor computes what the export must compute at the least, with plain numpy
a batch at a time: every patch's (N+1)² samples of its Bézier surface in float64
stored as float32, their unit normals, and the triangle indices. The export
also writes seam-exact boundaries, materials, JSON and the GLB container.
``python -m benchmarks export`` prints them with the others;
``python -m benchmarks.export`` alone.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from collections.abc import Callable

import numpy as np

import avalint
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.model import Model
from benchmarks import measure

Row = Callable[[str, str, str, str, str, "bool | None"], None]


def curved_grid(nx: int, ny: int) -> Model:
    """An nx × ny grid with every point lifted by one smooth function of itself (shared edges stay shared)."""
    model = samples.grid(nx, ny)

    def bend(points: np.ndarray) -> np.ndarray:
        p = points.astype(np.float64)
        bent = p.copy()
        bent[..., 2] += 0.3 * np.sin(0.13 * p[..., 0]) * np.cos(0.07 * p[..., 1]) + 1e-3 * p[..., 0] * p[..., 1]
        return bent.astype(np.float32)

    patches = model.patches.copy()
    patches.controls[:] = bend(patches.controls)
    return Model(vertices=bend(model.vertices), patches=patches)


def plain_numpy(model: Model, n: int, batch: int = 1 << 16) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples (float32), unit normals (float32) and uint32 indices of every patch, nothing else: the
    Bernstein matrix times the grids in float64, ``batch`` samples at a time into the outputs (so that
    its temporaries stay in cache and it pays no page faults for them)."""
    corners, controls = model.patches.corners, model.patches.controls
    count = len(corners)
    t = np.arange(n + 1) / n
    s = 1 - t
    weights = np.stack([s**3, 3 * s * s * t, 3 * s * t * t, t**3], 1)
    slopes = np.stack([-3 * s * s, 3 * s * s - 6 * s * t, 6 * s * t - 3 * t * t, 3 * t * t], 1)
    per = (n + 1) ** 2
    matrix = np.concatenate([np.einsum("ai,bj->abij", a, b).reshape(per, 16)
                             for a, b in ((weights, weights), (weights, slopes), (slopes, weights))])
    positions = np.empty((count, per, 3), np.float32)
    normals = np.empty((count, per, 3), np.float32)
    step = max(1, batch // per)
    for start in range(0, count, step):
        stop = min(start + step, count)
        grid = np.empty((stop - start, 16, 3))
        grid[:, list(L.CORNER_GRID)] = model.vertices[corners[start:stop]]
        grid[:, list(L.CONTROL_GRID)] = controls[start:stop]
        values = np.matmul(matrix, grid)  # (k, 3 per, 3)
        positions[start:stop] = values[:, :per]
        cross = np.cross(values[:, per:2 * per], values[:, 2 * per:])
        cross /= np.sqrt(np.einsum("kac,kac->ka", cross, cross))[..., None]
        normals[start:stop] = cross
    row, col = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (row * (n + 1) + col).ravel()
    local = np.concatenate([np.stack([a, a + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + n + 1], 1)]).ravel()
    indices = (local[None] + (np.arange(count) * per)[:, None]).astype(np.uint32)
    return positions, normals, indices


def peak_memory(fn: Callable[[], object]) -> tuple[int, object]:
    """Peak bytes allocated (numpy included) while ``fn`` runs, above what was allocated before; its result."""
    tracemalloc.start()
    try:
        result = fn()
        return tracemalloc.get_traced_memory()[1], result
    finally:
        tracemalloc.stop()


def grid_figures(row: Row, repeat: int, side: int = 150, n: int = 8) -> None:
    model = curved_grid(side, side)
    data = avalint.export(model, tessellation=n)  # once first: the same pages for both
    plain_numpy(model, n)
    pairs = [(measure.cpu_time(lambda: plain_numpy(model, n), 1), measure.cpu_time(
        lambda: avalint.export(model, tessellation=n), 1)) for _ in range(repeat)]
    anchor = float(np.median([a for a, _ in pairs]))
    ours = float(np.median([b for _, b in pairs]))
    patches = f"{side * side:,}".replace(",", " ")
    row(f"export {side} × {side} curved grid ({patches} patches), tessellation {n}, CPU",
        f"{ours:.2f} s", f"plain numpy {anchor:.2f} s", f"{ours / anchor:.2f}× numpy", "≤ 3× numpy",
        ours <= 3 * anchor)
    peak, _ = peak_memory(lambda: avalint.export(model, tessellation=n))
    row(f"export {side} × {side}, tessellation {n}: peak memory", f"{peak / 1e6:.0f} MB",
        f"output {len(data) / 1e6:.0f} MB", f"{peak / len(data):.2f}× output", "≤ 2× output", peak <= 2 * len(data))


def w1_figure(row: Row, data: bytes, n: int = 4) -> None:
    model = avalint.loads(data)
    start = time.process_time()
    out = avalint.export(model, tessellation=n)
    ours = time.process_time() - start
    start = time.process_time()
    plain_numpy(model, n)
    anchor = time.process_time() - start
    row(f"export W1 (250 000 patches, 1 000 bones: skinned), tessellation {n}",
        f"{ours:.2f} s, {len(out) / 1e6:.0f} MB", f"plain numpy {anchor:.2f} s (no skin)",
        f"{ours / anchor:.2f}× numpy", "(figure only)", None)


def run(repeat: int, row: Row, w1: bytes | None = None) -> None:
    grid_figures(row, repeat)
    if w1 is not None:
        w1_figure(row, w1)


def print_row(figure: str, ours: str, anchor: str, ratio: str, target: str, met: bool | None) -> None:
    verdict = "n/a" if met is None else ("met" if met else "MISSED")
    print(f"{figure}: {ours} | {anchor} | {ratio} | target {target}: {verdict}", flush=True)


if __name__ == "__main__":
    from benchmarks import workloads as W

    parser = argparse.ArgumentParser(prog="python -m benchmarks.export", description=__doc__)
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure; the median is printed")
    parser.add_argument("--no-w1", action="store_true", help="leave out the W1 figure")
    arguments = parser.parse_args()
    w1 = None if arguments.no_w1 else W.cached("w1_geometry.ava", W.w1_geometry).read_bytes()
    run(arguments.repeat, print_row, w1)

"""Sample models built in code: the corpus generator, the benchmarks and the tests use them.

Every builder is deterministic. Patches are bilinear over their four corners, so
neighbours that share two corners share the whole boundary curve exactly (R9):
a point of an edge is computed as ``A·a + B·b`` from the same two constants,
whichever way the edge is walked.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from avalint.format.codec import layout as L
from avalint.format.model import Bone, Model, Patches, Texture

# Grid coordinate (row, col) of each control point of R6, with p1 at (0, 0).
_CONTROL_RC = np.array([divmod(g, 4) for g in L.CONTROL_GRID], dtype=np.int64)
_THIRDS = np.array([1.0, 2.0 / 3.0, 1.0 / 3.0, 0.0])  # weight of the first end at 0, 1/3, 2/3, 1

DEFAULT_ATTRIBUTES = np.array(
    [0.5, 0.5, 0.5, 0.1, 0.2, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 10.0, 0.5], np.float32
)


def bilinear_controls(p1: np.ndarray, p4: np.ndarray, p16: np.ndarray, p13: np.ndarray) -> np.ndarray:
    """(P, 12, 3) float32 control points, bilinear over corners given as (P, 3) arrays."""
    p1, p4, p16, p13 = (np.asarray(p, np.float64).reshape(-1, 3) for p in (p1, p4, p16, p13))
    rows, cols = _CONTROL_RC[:, 0], _CONTROL_RC[:, 1]
    a_u, b_u = _THIRDS[cols], _THIRDS[::-1][cols]  # weights along p1 -> p4
    a_v, b_v = _THIRDS[rows], _THIRDS[::-1][rows]  # weights along p1 -> p13
    top = a_u[None, :, None] * p1[:, None, :] + b_u[None, :, None] * p4[:, None, :]
    bottom = a_u[None, :, None] * p13[:, None, :] + b_u[None, :, None] * p16[:, None, :]
    edge_rows = (rows == 0) | (rows == 3)
    mixed = a_v[None, :, None] * top + b_v[None, :, None] * bottom
    # On the top and bottom edges use the edge expression itself, so no zero-weight term changes rounding.
    points = np.where(edge_rows[None, :, None], np.where((rows == 0)[None, :, None], top, bottom), mixed)
    left = a_v[None, :, None] * p1[:, None, :] + b_v[None, :, None] * p13[:, None, :]
    right = a_v[None, :, None] * p4[:, None, :] + b_v[None, :, None] * p16[:, None, :]
    points = np.where((cols == 0)[None, :, None] & ~edge_rows[None, :, None], left, points)
    points = np.where((cols == 3)[None, :, None] & ~edge_rows[None, :, None], right, points)
    return points.astype(np.float32)


def patches_for(vertices: ArrayLike, corners: ArrayLike, attributes: np.ndarray | None = None) -> Patches:
    """Bilinear patches over ``corners`` (P, 4) indices into ``vertices`` (N, 3)."""
    corners = np.array(corners, np.int32).reshape(-1, 4)  # a copy: a model's corners are its own
    v = np.asarray(vertices, np.float32)
    controls = bilinear_controls(v[corners[:, 0]], v[corners[:, 1]], v[corners[:, 2]], v[corners[:, 3]])
    if attributes is None:
        attributes = np.broadcast_to(DEFAULT_ATTRIBUTES, (len(corners), 16))
    return Patches(corners, controls, np.array(attributes, np.float32))


def grid(nx: int, ny: int, *, spacing: float = 1.0, header_id: bytes = b"AVA1") -> Model:
    """A flat nx × ny sheet of patches, consistently oriented, (nx+1)(ny+1) vertices."""
    xs, ys = np.meshgrid(np.arange(nx + 1) * spacing, np.arange(ny + 1) * spacing)
    vertices = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], axis=1).astype(np.float32)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    v = (j * (nx + 1) + i).ravel()
    corners = np.stack([v, v + 1, v + nx + 2, v + nx + 1], axis=1)
    return Model(vertices=vertices, patches=patches_for(vertices, corners), header_id=header_id)


CUBE_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], np.float32
)
# Six faces walked so that every shared edge is walked in opposite directions (R9).
CUBE_CORNERS = np.array(
    [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]], np.int32
)


def cube(header_id: bytes = b"AVA1") -> Model:
    """A closed, consistently oriented unit cube of six flat patches."""
    return Model(vertices=CUBE_VERTICES.copy(), patches=patches_for(CUBE_VERTICES, CUBE_CORNERS), header_id=header_id)


def with_textures(model: Model, textures: dict[int, np.ndarray]) -> Model:
    """A copy of ``model`` whose patches carry these (H, W, 4) uint8 textures."""
    patches = model.patches.copy()
    for index, pixels in textures.items():
        patches.textures[index] = Texture.from_pixels(pixels)
    return Model(
        vertices=model.vertices, patches=patches, bones=list(model.bones),
        header_id=model.header_id, reserved=model.reserved,
    )


def gradient(width: int, height: int) -> np.ndarray:
    x = np.linspace(0, 255, width, dtype=np.float64)[None, :]
    y = np.linspace(0, 255, height, dtype=np.float64)[:, None]
    pixels = np.empty((height, width, 4), np.uint8)
    pixels[..., 0] = np.broadcast_to(x, (height, width))
    pixels[..., 1] = np.broadcast_to(y, (height, width))
    pixels[..., 2] = 128
    pixels[..., 3] = 255
    return pixels


def noise(width: int, height: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (height, width, 4), dtype=np.uint8)


def mixed(width: int, height: int, seed: int = 0) -> np.ndarray:
    """Flat areas, gradients and noise in one image (the texture workload of the benchmarks)."""
    pixels = gradient(width, height)
    flat_end, noise_start = height // 3, height - height // 3
    pixels[:flat_end] = (200, 30, 30, 255)
    pixels[noise_start:] = noise(width, height - noise_start, seed)
    return pixels


def bones_covering(vertex_count: int, bone_count: int, *, chain: bool = False) -> list[Bone]:
    """``bone_count`` bones splitting the vertices 0 … vertex_count−1 between them.

    A flat list of roots under one root by default; ``chain`` makes each bone the
    child of the one before (a deep tree, read iteratively by R13).
    """
    bones = []
    bounds = np.linspace(0, vertex_count, bone_count + 1).astype(np.int64)
    for index in range(bone_count):
        parent = None if index == 0 else (index - 1 if chain else 0)
        bones.append(
            Bone(
                name=f"bone_{index}".encode(),
                parent=parent,
                translate=(float(index), 0.0, 0.0),
                roll=(0.0, 1.0, 0.0),
                vertices=np.arange(bounds[index], bounds[index + 1], dtype=np.int32),
            )
        )
    return bones

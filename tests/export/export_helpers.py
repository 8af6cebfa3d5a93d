"""What the export tests share: the Khronos glTF-Validator run once for many files, a GLB reader
written here (struct and numpy, nothing of avalint), and the generated models."""

from __future__ import annotations

import json
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from avalint.format import samples
from avalint.format.model import Bone, Model

REPOSITORY = Path(__file__).resolve().parents[2]
CORPUS = REPOSITORY / "corpus"
TOOLS = REPOSITORY / "tools" / "gltf"
VALIDATE = TOOLS / "validate.js"

COMPONENTS = {5120: "i1", 5121: "u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def validate(paths: list[Path]) -> dict[str, dict]:
    """The validator's report of each file (by its path as given), all from one node process.

    Fails (never skips) when node or the installed package is missing: CI installs them with
    ``(cd tools/gltf && npm ci)``.
    """
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is not on PATH: the export tests run the Khronos glTF-Validator with it")
    if not (TOOLS / "node_modules" / "gltf-validator").is_dir():
        pytest.fail("gltf-validator is not installed: run (cd tools/gltf && npm ci)")
    done = subprocess.run([node, str(VALIDATE), *map(str, paths)], capture_output=True, check=False)
    if done.returncode != 0:
        pytest.fail(f"validate.js failed ({done.returncode}): {done.stderr.decode(errors='replace')}")
    return json.loads(done.stdout)


class Glb:
    """A GLB file read back: ``json`` and the arrays of its accessors."""

    def __init__(self, data: bytes) -> None:
        magic, version, length = struct.unpack_from("<III", data, 0)
        assert (magic, version, length) == (0x46546C67, 2, len(data))
        size, kind = struct.unpack_from("<II", data, 12)
        assert kind == 0x4E4F534A
        self.json = json.loads(data[20:20 + size])
        at = 20 + size
        self.bin = b""
        if at < len(data):
            size, kind = struct.unpack_from("<II", data, at)
            assert kind == 0x004E4942
            self.bin = data[at + 8:at + 8 + size]

    def view(self, number: int) -> bytes:
        view = self.json["bufferViews"][number]
        start = view.get("byteOffset", 0)
        return self.bin[start:start + view["byteLength"]]

    def accessor(self, number: int) -> np.ndarray:
        accessor = self.json["accessors"][number]
        dtype = np.dtype(COMPONENTS[accessor["componentType"]])
        width = WIDTHS[accessor["type"]]
        raw = self.view(accessor["bufferView"])
        start = accessor.get("byteOffset", 0)
        array = np.frombuffer(raw, dtype, count=accessor["count"] * width, offset=start)
        return array.reshape(accessor["count"], width) if width > 1 else array

    def primitives(self) -> list[dict]:
        return self.json["meshes"][0]["primitives"] if "meshes" in self.json else []

    def attribute(self, primitive: dict, name: str) -> np.ndarray:
        return self.accessor(primitive["attributes"][name])


def curve(model: Model, amount: float = 0.3) -> Model:
    """``model`` with every point (vertices and controls) moved by the same smooth function of the
    point itself: shared edges stay exactly shared, and the surface is curved."""

    def bend(points: np.ndarray) -> np.ndarray:
        p = points.astype(np.float64)
        lift = amount * np.sin(1.3 * p[..., 0]) * np.cos(0.7 * p[..., 1]) + 0.1 * p[..., 0] * p[..., 1]
        bent = p.copy()
        bent[..., 2] += lift
        return bent.astype(np.float32)

    patches = model.patches.copy()
    patches.controls[:] = bend(patches.controls)
    return Model(vertices=bend(model.vertices), patches=patches, bones=list(model.bones),
                 header_id=model.header_id)


def ball() -> Model:
    """A closed, curved model: the unit cube's six patches with every point pushed towards a sphere."""
    cube = samples.cube()

    def puff(points: np.ndarray) -> np.ndarray:
        p = points.astype(np.float64) - 0.5
        radius = np.linalg.norm(p, axis=-1, keepdims=True)
        return (p / radius * (0.5 * radius + 0.4)).astype(np.float32)

    patches = cube.patches.copy()
    patches.controls[:] = puff(patches.controls)
    return Model(vertices=puff(cube.vertices), patches=patches)


def rigged() -> Model:
    """A curved 4 × 3 grid whose vertices are split between a root and two children, translated."""
    model = curve(samples.grid(4, 3))
    count = len(model.vertices)
    thirds = np.array_split(np.arange(count, dtype=np.int32), 3)
    model.bones = [
        Bone(name=b"hip", parent=None, translate=(0.5, 0.25, 0.0), vertices=thirds[0]),
        Bone(name=b"leg \xff", parent=0, translate=(1.0, 0.0, 0.5), rotate=(0.0, 1.0, 0.0), vertices=thirds[1]),
        Bone(name=b"foot", parent=1, translate=(0.0, -2.0, 0.25), vertices=thirds[2]),
    ]
    return model


def textured() -> Model:
    """A curved 3 × 2 grid: two patches share one texture, one has its own, the rest none."""
    model = curve(samples.grid(3, 2))
    shared = samples.mixed(5, 3, seed=1)
    return samples.with_textures(model, {0: shared, 2: shared, 4: samples.noise(7, 9, seed=2)})


def bezier(grid: np.ndarray, u: float, v: float) -> np.ndarray:
    """S(u, v) of a (4, 4, 3) grid (rows along v, columns along u) by de Casteljau, in float64."""

    def casteljau(points: np.ndarray, t: float) -> np.ndarray:
        points = points.astype(np.float64)
        while len(points) > 1:
            points = (1 - t) * points[:-1] + t * points[1:]
        return points[0]

    return casteljau(np.array([casteljau(row, u) for row in grid]), v)


def patch_grid(model: Model, patch: int) -> np.ndarray:
    """The (4, 4, 3) control grid of a patch: corners from the vertices (R5), the rest in R6 order."""
    grid = np.empty((16, 3), np.float64)
    corners = model.patches.corners[patch]
    grid[[0, 3, 15, 12]] = model.vertices[corners]
    grid[[1, 2, 4, 5, 6, 7, 8, 9, 10, 11, 13, 14]] = model.patches.controls[patch]
    return grid.reshape(4, 4, 3)


def random_model(seed: int) -> Model:
    """A small model of anything a file may hold: random points (some not finite), corners (some out of
    range, some repeated), attributes (some NaN or out of range), textures and a bone tree."""
    rng = np.random.default_rng(seed)
    count = int(rng.integers(1, 12))
    vertices = rng.normal(0, 2, (count, 3)).astype(np.float32)
    patches = int(rng.integers(1, 8))
    corners = rng.integers(0, count, (patches, 4))
    attributes = rng.normal(0.5, 1, (patches, 16)).astype(np.float32)
    attributes[rng.random((patches, 16)) < 0.05] = np.nan
    built = samples.patches_for(vertices, corners, attributes)
    built.controls[:] += rng.normal(0, 0.5, built.controls.shape).astype(np.float32)
    if rng.random() < 0.3:
        built.corners[0, int(rng.integers(4))] = count + 3
    if rng.random() < 0.3:
        vertices[int(rng.integers(count))] = np.nan
    model = Model(vertices=vertices, patches=built)
    textures = {int(p): samples.noise(int(rng.integers(1, 9)), int(rng.integers(1, 9)), seed=seed + int(p))
                for p in np.flatnonzero(rng.random(patches) < 0.4)}
    model = samples.with_textures(model, textures)
    bones = int(rng.integers(0, 5))
    owners = rng.integers(0, max(bones, 1), count)
    parents: list[int | None] = []
    for number in range(bones):
        chain = []  # pre-order: a bone's parent is the bone before it or one of that bone's ancestors
        above = number - 1 if number else None
        while above is not None:
            chain.append(above)
            above = parents[above]
        parents.append(None if not chain or rng.random() < 0.3 else chain[int(rng.integers(len(chain)))])
    model.bones = [
        Bone(name=bytes(rng.integers(1, 256, int(rng.integers(0, 6)), dtype=np.uint8)), parent=parent,
             translate=rng.normal(0, 1, 3), rotate=rng.normal(0, 1, 3),
             vertices=np.flatnonzero(owners == number).astype(np.int32))
        for number, parent in enumerate(parents)
    ]
    if bones > 1 and rng.random() < 0.3:
        model.bones[0].vertices = np.arange(count, dtype=np.int32)  # every vertex in two bones: no skin
    return model

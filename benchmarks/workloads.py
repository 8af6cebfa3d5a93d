"""The benchmark workloads, built with a fixed seed into a scratch directory.

W1–W4 are the speed workloads (one large geometry file, one of large textures, 2 000 and
20 000 small files); H1–H3 are the hardening ones (a million vertices for AVA206's search,
100 000 bones, textures that expand 64 : 1).
"""

from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np

import avalint
from avalint.format import samples
from avalint.format.codec import layout as L

SEED = 1997


def w1_geometry() -> bytes:
    """W1: 250 000 patches on a 500 × 500 grid, 251 001 vertices, 1 000 bones covering every vertex."""
    model = samples.grid(500, 500)
    model.bones = samples.bones_covering(len(model.vertices), 1000)
    return avalint.dumps(model)


def w2_textures(count: int = 64, size: int = 512) -> bytes:
    """W2: ``count`` patches with size × size textures of mixed content (flat areas, gradients, noise)."""
    model = samples.grid(8, count // 8)
    images = {}
    for index in range(count):
        pixels = samples.mixed(size, size, seed=SEED + index)
        # Vary where the flat and noisy bands fall so the textures are not identical.
        images[index] = np.roll(pixels, shift=(index * 37) % size, axis=0)
    return avalint.dumps(samples.with_textures(model, images))


def w3_many_files(directory: Path, count: int = 2000, findings: bool = False) -> Path:
    """W3: ``count`` small files (cubes, every 50th with a small texture); with ``findings``, each
    cube's end id differs from its header id (AVA105) and patch 0's roughness is negative (AVA403)."""
    directory.mkdir(parents=True, exist_ok=True)
    model = samples.cube()
    if findings:
        model.end_id = b"XXXX"
        model.patches.attributes[0, L.ATTRIBUTE_INDEX["roughness"]] = -1.0
    cube = avalint.dumps(model)
    textured = avalint.dumps(samples.with_textures(model, {0: samples.mixed(16, 16, seed=SEED)}))
    for index in range(count):
        (directory / f"model_{index:04d}.ava").write_bytes(textured if index % 50 == 0 else cube)
    return directory


def h1_vertices(count: int = 1_000_000, crowd: int = 0) -> bytes:
    """H1: ``count`` vertices at random positions, ``crowd`` of them moved onto vertex 0 (AVA206's search)."""
    rng = np.random.default_rng(SEED)
    vertices = rng.random((count, 3)).astype(np.float32)
    if crowd:
        vertices[rng.choice(count, crowd, replace=False)] = vertices[0]
    return avalint.dumps(avalint.format.model.Model(vertices=vertices))


def h2_bones(count: int = 100_000) -> bytes:
    """H2: a cube rigged with ``count`` small bones (short names, roots of ten bones each).

    The first eight skin the cube.
    """
    model = samples.cube()
    out = bytearray(avalint.dumps(model)[:-4])  # everything but the end id; the bones follow the reserved field
    for index in range(count):
        root = index - index % 10
        last = min(root + 9, count - 1)  # the last child of this root
        if index == root:  # R13: its children follow it, then the next root
            progeny, sibling = int(last > root), int(root + 10 < count)
        else:
            progeny, sibling = 0, int(index < last)
        vertices = [index] if index < 8 else []
        out += struct.pack("<ii", progeny, sibling) + b"bone%d\0" % index
        out += struct.pack("<9fi", *([0.0] * 9), len(vertices)) + struct.pack(f"<{len(vertices)}i", *vertices)
    return bytes(out + model.header_id)


def h3_expanding_textures(count: int = 32, side: int = 512) -> bytes:
    """H3: ``count`` side × side textures of one colour with a no-op each: PackBits' 64 : 1, re-packed by AVA302."""
    model = samples.grid(8, -(-count // 8))
    row = b"\x81\x07" * (side // 128)  # runs of 128: 2 bytes for 128 pixels
    chunk = b"\x80" + row * (4 * side)
    for index in range(count):
        model.patches.textures[index] = avalint.format.model.Texture(side, side, chunk)
    return avalint.dumps(model)


def w1_wrong_end_id() -> bytes:
    """W1 with one safe fix to make: its end id differs from its header id (AVA105)."""
    data = w1_geometry()
    return data[:-4] + b"XXXX"  # W1 has no trailing data: the end id is its last four bytes


def small_valid() -> bytes:
    """The smallest workload: one valid cube (start-up of a check, nothing else)."""
    return avalint.dumps(samples.cube())


def hostile_vertex_count() -> bytes:
    """A 50-byte file claiming 2^31 − 1 vertices."""
    data = L.MAGIC + b"AVA1" + struct.pack("<ii", 1, 2**31 - 1)
    return data + bytes(50 - len(data))


def hostile_texture() -> bytes:
    """A file whose one patch claims a 60 000 × 60 000 texture."""
    model = samples.grid(1, 1)
    model.patches.textures[0] = avalint.format.model.Texture(60_000, 60_000, b"\x81\x00" * 64)
    return avalint.dumps(model)


def scratch() -> Path:
    path = Path(os.environ.get("AVALINT_BENCH_DIR", Path(__file__).resolve().parent / ".data"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def config() -> Path:
    """The configuration the benchmarks check with: the defaults, but files git ignores are checked too.

    The scratch directory is usually ``benchmarks/.data/``, which the repository's
    ``.gitignore`` names: with the default ``respect-gitignore``, a directory walk
    there would find no file at all.
    """
    path = scratch() / "avalint.toml"
    if not path.exists():
        path.write_text("respect-gitignore = false\n", encoding="utf-8")
    return path


def cached(name: str, build) -> Path:
    """Build a workload file once per scratch directory (the seed makes it the same every time)."""
    path = scratch() / name
    if not path.exists():
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(build())
        tmp.replace(path)
    return path


W4_FILES = 20_000


def w4_many_files(directory: Path, count: int = W4_FILES) -> Path:
    """W4: ``count`` small files, as W3's (a repository of many assets), built once per scratch directory."""
    if not (directory / f"model_{count - 1:04d}.ava").exists():
        w3_many_files(directory, count)
    return directory

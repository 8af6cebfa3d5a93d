"""Salvage figures (SPEC §9): cut files and corrupted counts over 1 000 varied models each."""

from __future__ import annotations

import struct
import time

import numpy as np

import avalint
from avalint import samples
from avalint.codec import layout as L
from avalint.salvage import salvage_bytes

MODELS = 1000


def varied_model(rng: np.random.Generator) -> bytes:
    """A grid of 1-16 x 1-16 patches with uneven heights, textures on some patches, 0-24 bones."""
    model = samples.grid(int(rng.integers(1, 17)), int(rng.integers(1, 17)), header_id=rng.bytes(4))
    vertices = model.vertices.copy()
    vertices[:, 2] = rng.normal(0, 1, len(vertices)).astype(np.float32)
    model = avalint.model.Model(vertices=vertices, patches=samples.patches_for(vertices, model.patches.corners),
                                header_id=model.header_id, reserved=rng.bytes(4))
    textured = rng.random(len(model.patches)) < rng.choice([0.0, 0.1, 0.5])
    images = {int(i): samples.mixed(int(rng.integers(1, 33)), int(rng.integers(3, 17)), seed=int(i))
              for i in np.flatnonzero(textured)}
    model = samples.with_textures(model, images)
    bones = int(rng.choice([0, 0, 1, 4, 24]))
    if bones:
        model.bones = samples.bones_covering(len(model.vertices), bones, chain=bool(rng.integers(2)))
    return avalint.dumps(model)


def complete_before(data: bytes, cut: int) -> int:
    """Records (vertices, patches whose corners index kept vertices, bones) wholly before ``cut``."""
    model = avalint.loads(data)
    layout = model.layout
    # A whole file: every offset is known.
    assert layout is not None and layout.vertices_offset is not None and layout.reserved_offset is not None
    vertices = max(0, min(len(model.vertices), (cut - layout.vertices_offset) // L.VERTEX_SIZE))
    if cut < layout.vertices_offset:
        vertices = 0
    ends = [start + L.PATCH_SIZE + (L.TEXTURE_SIZE_FIELD + len(model.patches.textures[i].chunk)
                                    if i in model.patches.textures else 0)
            for i, start in enumerate(layout.patch_offsets.tolist())]
    patches = sum(end <= cut for end in ends) if vertices == len(model.vertices) else 0
    reserved = cut >= layout.reserved_offset + L.RESERVED_SIZE
    bones = sum(bone.end <= cut for bone in layout.bones) if reserved else 0
    return vertices + patches + bones


def kept_records(out: bytes | None) -> tuple[int, bool]:
    if out is None:
        return 0, True
    model = avalint.loads(out)
    return len(model.vertices) + len(model.patches) + len(model.bones), model.complete


def cut_files(seed: int = 1997) -> dict:
    rng = np.random.default_rng(seed)
    complete = kept = whole = written = 0
    for _ in range(MODELS):
        data = varied_model(rng)
        cut = int(rng.integers(0, len(data)))
        out, _ = salvage_bytes(data[:cut])
        complete += complete_before(data, cut)
        records, decodes = kept_records(out)
        kept += records
        written += out is not None
        whole += out is not None and decodes
    return {"recovered": kept / complete, "decodes": whole / written, "written": written}


def count_fields(data: bytes) -> list[int]:
    layout = avalint.loads(data).layout
    assert layout is not None and layout.patch_count_offset is not None  # a whole file
    return [L.HEADER_SIZE, layout.patch_count_offset, *layout.texture_size_offsets.values(),
            *(bone.count_offset for bone in layout.bones)]


def corrupted_counts(seed: int = 1998) -> dict:
    from avalint.engine import check_bytes

    rng = np.random.default_rng(seed)
    restored = 0
    megabytes = salvage_time = check_time = 0.0
    kinds: dict[str, list[int]] = {}
    for _ in range(MODELS):
        data = varied_model(rng)
        offset = int(rng.choice(count_fields(data)))
        bad = int(rng.integers(-(2**31), -1)) if rng.integers(2) else int(rng.integers(len(data), 2**31 - 1))
        damaged = bytearray(data)
        struct.pack_into("<i", damaged, offset, bad)
        start = time.perf_counter()
        out, report = salvage_bytes(bytes(damaged))
        salvage_time += time.perf_counter() - start
        start = time.perf_counter()
        check_bytes(data)
        check_time += time.perf_counter() - start
        megabytes += len(data) / 1e6
        ok = out == data
        restored += ok
        pointer = report.damage[-1].pointer
        kind = "bone vertices" if pointer.startswith("/bones/") else pointer.split("/")[-1]
        kinds.setdefault(kind, []).append(ok)
    return {
        "restored": restored / MODELS,
        "salvage_s_per_mb": salvage_time / megabytes,
        "check_s_per_mb": check_time / megabytes,
        "by_field": {kind: (sum(oks) / len(oks), len(oks)) for kind, oks in sorted(kinds.items())},
        "megabytes": megabytes,
    }


def large_file(data: bytes) -> dict:
    """Seconds to salvage a large file with its vertex count corrupted, and cut in half."""
    damaged = bytearray(data)
    struct.pack_into("<i", damaged, L.HEADER_SIZE, -1)
    start = time.perf_counter()
    out, _ = salvage_bytes(bytes(damaged))
    count = time.perf_counter() - start
    start = time.perf_counter()
    salvage_bytes(data[: len(data) // 2])
    cut = time.perf_counter() - start
    return {"count_s": count, "count_restored": out == data, "cut_s": cut}

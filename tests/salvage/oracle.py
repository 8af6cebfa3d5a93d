"""What salvage must keep, computed from the model and the layout of SPEC §1, never from salvage itself.

``complete_records`` says which records of ``dumps(model)`` lie wholly before a
cut; ``assert_keeps`` compares a salvaged file with those records of the model.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

import avalint
from avalint.format.codec import layout as L
from avalint.format.model import Model


@dataclass(frozen=True)
class Layout:
    """Byte offsets of every field of an encoded model (SPEC §1), from the model alone."""

    patch_count: int
    patch_ends: list[int]  # end of each record, texture chunk included
    reserved: int
    bone_ends: list[int]
    bone_count_fields: list[int]
    texture_size_fields: dict[int, int]
    end_id: int

    @classmethod
    def of(cls, model: Model) -> Layout:
        patch_count = L.HEADER_SIZE + L.COUNT_SIZE + L.VERTEX_SIZE * len(model.vertices)
        offset = patch_count + L.COUNT_SIZE
        ends, sizes = [], {}
        for index in range(len(model.patches)):
            offset += L.PATCH_SIZE
            texture = model.patches.textures.get(index)
            if texture is not None:
                sizes[index] = offset
                offset += L.TEXTURE_SIZE_FIELD + len(texture.chunk)
            ends.append(offset)
        reserved = offset
        offset += L.RESERVED_SIZE
        bone_ends, counts = [], []
        for bone in model.bones:
            offset += L.BONE_FLAGS_SIZE + len(bone.name) + 1 + 36
            counts.append(offset)
            offset += 4 + 4 * len(bone.vertices)
            bone_ends.append(offset)
        return cls(patch_count, ends, reserved, bone_ends, counts, sizes, offset)

    def count_fields(self, model: Model) -> list[tuple[str, int]]:
        """(pointer, offset) of every count field a corruption can hit."""
        fields = [("/vertices", L.HEADER_SIZE), ("/patches", self.patch_count)]
        fields += [(f"/patches/{i}/texture/size", at) for i, at in self.texture_size_fields.items()]
        fields += [(f"/bones/{j}/vertices", at) for j, at in enumerate(self.bone_count_fields)]
        return fields


@dataclass(frozen=True)
class Kept:
    """The records of the model a cut at ``cut`` leaves whole."""

    vertices: int
    patches: list[int]
    bones: int
    reserved: bool


def complete_records(model: Model, cut: int, *, vertices_fit: bool = True) -> Kept:
    """The records wholly before ``cut``; ``vertices_fit`` False when a cut inside the vertices is a
    vertex count not trusted (the file is cut at the count: no vertex is kept)."""
    layout = Layout.of(model)
    first_vertex = L.HEADER_SIZE + L.COUNT_SIZE
    vertices = max(0, min(len(model.vertices), (cut - first_vertex) // L.VERTEX_SIZE))
    if cut < first_vertex or (not vertices_fit and vertices < len(model.vertices)):
        vertices = 0
    patches: list[int] = []
    if vertices == len(model.vertices) and cut >= layout.patch_count + L.COUNT_SIZE:
        corners = model.patches.corners
        for index, end in enumerate(layout.patch_ends):
            inside = bool(((corners[index] >= 0) & (corners[index] < vertices)).all())
            if end <= cut and inside:
                patches.append(index)
    reserved = cut >= layout.reserved + L.RESERVED_SIZE
    bones = sum(1 for end in layout.bone_ends if end <= cut) if reserved else 0
    return Kept(vertices, patches, bones, reserved)


def _bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def assert_keeps(model: Model, salvaged: bytes, kept: Kept) -> None:
    """The salvaged file decodes fully and holds exactly these records of the model, bit for bit."""
    out = avalint.loads(salvaged)
    failures = [a.code for a in out.decoder_anomalies if a.code in ("AVA101", "AVA102", "AVA103", "AVA104")]
    assert failures == [], out.decoder_anomalies
    assert out.magic == b"B" and out.version == 1 and out.header_id == model.header_id
    assert out.effective_end_id == model.header_id and out.trailing == b""
    assert _bits(out.vertices) == _bits(model.vertices[: kept.vertices])
    index = np.array(kept.patches, np.int64)
    assert len(out.patches) == len(kept.patches)
    for part in ("corners", "controls", "attributes"):
        assert _bits(getattr(out.patches, part)) == _bits(getattr(model.patches, part)[index])
    expected_textures = {new: model.patches.textures[old] for new, old in enumerate(kept.patches)
                         if old in model.patches.textures}
    assert out.patches.textures.keys() == expected_textures.keys()
    for new, texture in expected_textures.items():
        got = out.patches.textures[new]
        assert (got.width, got.height, got.chunk) == (texture.width, texture.height, texture.chunk)
    assert out.reserved == (model.reserved if kept.reserved else bytes(4))
    assert len(out.bones) == kept.bones
    for got_bone, bone in zip(out.bones, model.bones[: kept.bones], strict=False):
        assert (got_bone.name, got_bone.parent) == (bone.name, bone.parent)
        for part in ("translate", "rotate", "roll", "vertices"):
            assert _bits(getattr(got_bone, part)) == _bits(getattr(bone, part))


def with_i32(data: bytes, offset: int, value: int) -> bytes:
    out = bytearray(data)
    struct.pack_into("<i", out, offset, value)
    return bytes(out)


def findings(data: bytes) -> int:
    """R16: the findings of the default rules, every severity, group 6 (the budgets) left out."""
    return len(avalint.check(data, ignore=["AVA6"]))


def r16_choice(damaged: bytes, offset: int, working: list[int]) -> tuple[int | None, dict[int, int]]:
    """The value §9 and R16 take among the values that work (None: the file is cut at the count), and the
    findings of each when several work."""
    if len(working) <= 1:
        return (working[0] if working else None), {}
    counts = {value: findings(with_i32(damaged, offset, value)) for value in working}
    fewest = min(counts.values())
    best = [value for value, count in counts.items() if count == fewest]
    return (best[0] if len(best) == 1 else None), counts

"""Safe fixes keep the content (SPEC §2): damage a model in every way a safe fix repairs, fix, compare.

The clean models are canonical (R14), so fixing the damaged file must give back
the clean file byte for byte, and with it the same geometry, pixels and bones.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import avalint
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.decode import loads
from avalint.format.encode import bone_flags, dumps
from avalint.format.model import Patches, Texture
from tests.fix.fix_defects import canonical, literal_rows, packet_starts, stream_packed, with_noops

PACKINGS = ("canonical", "literal", "noop", "stream")


@st.composite
def pixels(draw):
    width, height = draw(st.integers(1, 9)), draw(st.integers(1, 5))
    kind = draw(st.sampled_from(["uniform", "gradient", "noise", "mixed", "stripes"]))
    seed = draw(st.integers(0, 2**16))
    if kind == "uniform":
        return np.full((height, width, 4), draw(st.integers(0, 255)), np.uint8)
    if kind == "gradient":
        return samples.gradient(width, height)
    if kind == "noise":
        return samples.noise(width, height, seed)
    if kind == "stripes":
        image = np.zeros((height, width, 4), np.uint8)
        image[:, ::2] = 255
        return image
    return samples.mixed(width, max(height, 3), seed)


def damaged_chunk(image: np.ndarray, packing: str, noop_at: list[int]) -> bytes | None:
    """A packing of ``image`` that one safe fix repairs, or None when this packing would be no defect."""
    planes = rle.pixels_to_planes(image)
    good = canonical(image)
    if packing == "literal":
        chunk = literal_rows(planes)
        return chunk if len(chunk) > len(good) else None  # AVA307 only for a longer packing
    if packing == "noop":
        starts = packet_starts(good)
        return with_noops(good, [starts[i % len(starts)] for i in noop_at] or [0])  # AVA302
    if packing == "stream":
        chunk = stream_packed(planes)
        scan = rle.scan(chunk, image.shape[1], image.shape[0])
        if len(scan.overruns) and scan.stream_exact:
            return chunk  # AVA301, stream-exact
        return chunk if scan.ok and len(chunk) > len(good) else None  # else AVA307 or nothing
    return None


@st.composite
def models_and_damage(draw):
    nx, ny = draw(st.integers(1, 3)), draw(st.integers(1, 3))
    header_id = draw(st.binary(min_size=4, max_size=4))
    clean = samples.grid(nx, ny, header_id=header_id)
    count = len(clean.patches)
    textured = draw(st.lists(st.integers(0, count - 1), unique=True, max_size=min(count, 3)))
    images = {index: draw(pixels()) for index in textured}
    clean = samples.with_textures(clean, images)
    bone_count = draw(st.integers(0, 4))
    if bone_count:
        clean = replace(clean, bones=samples.bones_covering(len(clean.vertices), bone_count, chain=draw(st.booleans())))

    textures = dict(clean.patches.textures)
    for index, image in images.items():
        packing = draw(st.sampled_from(PACKINGS))
        chunk = damaged_chunk(image, packing, draw(st.lists(st.integers(0, 10**6), max_size=3)))
        if chunk is not None:
            textures[index] = Texture(image.shape[1], image.shape[0], chunk)
    patches = Patches(clean.patches.corners, clean.patches.controls, clean.patches.attributes, textures)

    bones = []
    flags = bone_flags(clean.bones)
    for bone, (progeny, sibling) in zip(clean.bones, flags, strict=False):
        if draw(st.booleans()):  # AVA501: any non-zero flag reads as 1 (R13)
            value = draw(st.integers(2, 2**31 - 1))
            bone = replace(bone, stored_flags=(value if progeny else 0, value if sibling else 0))
        if len(bone.vertices) and draw(st.booleans()):  # AVA503: repeats after the first listing
            repeats = draw(st.lists(st.sampled_from(bone.vertices.tolist()), min_size=1, max_size=4))
            bone = replace(bone, vertices=np.concatenate([bone.vertices, np.array(repeats, np.int32)]))
        bones.append(bone)

    end_id = clean.header_id
    if draw(st.booleans()):  # AVA105
        end_id = draw(st.binary(min_size=4, max_size=4).filter(lambda b: b != clean.header_id))
    return clean, replace(clean, patches=patches, bones=bones, end_id=end_id)


@settings(max_examples=80)
@given(models_and_damage())
def test_safe_fixes_restore_the_clean_file(case):
    clean, damaged = case
    expected = dumps(clean)
    data = dumps(damaged)
    result = avalint.fix(data)
    assert result.refused is None
    assert {applied.applicability.value for applied in result.applied} <= {"safe"}
    assert result.remaining == ()
    assert result.data == expected
    fixed = loads(result.data)
    # The same geometry, pixels and bones, field by field.
    assert np.array_equal(fixed.vertices, clean.vertices)
    assert fixed.patches == clean.patches
    for index, texture in clean.patches.textures.items():
        assert np.array_equal(fixed.patches.textures[index].pixels, texture.pixels)
    assert [(b.name, b.parent, b.vertices.tolist()) for b in fixed.bones] == [
        (b.name, b.parent, b.vertices.tolist()) for b in clean.bones
    ]
    assert all(
        np.array_equal(getattr(x, part), getattr(y, part))
        for x, y in zip(fixed.bones, clean.bones, strict=False)
        for part in ("translate", "rotate", "roll")
    )
    assert result.changed == (data != expected)
    assert not avalint.fix(result.data).changed


@settings(max_examples=40)
@given(models_and_damage())
def test_unsafe_fixes_find_nothing_more_on_the_repaired_file(case):
    _, damaged = case
    result = avalint.fix(dumps(damaged), unsafe=True)
    assert {applied.applicability.value for applied in result.applied} <= {"safe"}
    assert result.unsafe_available == 0

"""Hypothesis strategies for valid models: any bits in the floats, textures of every kind, bone trees."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from avalint.format import samples
from avalint.format.encode import bone_flags
from avalint.format.model import Bone, Model, Patches, Texture

FOUR_BYTES = st.binary(min_size=4, max_size=4)
NAMES = st.binary(max_size=6).map(lambda b: b.replace(b"\0", b"\x01"))


def f32(draw, shape) -> np.ndarray:
    count = int(np.prod(shape))
    raw = draw(st.binary(min_size=4 * count, max_size=4 * count))
    return np.frombuffer(raw, "<f4").astype(np.float32).reshape(shape)


@st.composite
def textures(draw) -> Texture:
    if draw(st.booleans()):
        shape = (draw(st.integers(1, 3)), draw(st.integers(1, 20)), 4)
        return Texture.from_pixels(draw(hnp.arrays(np.uint8, shape, elements=st.sampled_from([0, 7, 200, 255]))))
    return Texture(draw(st.integers(1, 6)), draw(st.integers(1, 3)), draw(st.binary(max_size=24)))


@st.composite
def bone_trees(draw, vertex_count: int, in_range: bool) -> list[Bone]:
    """Bones in pre-order (R13), stored flags sometimes other than 1 where the tree has a record."""
    parents: list[int | None] = []
    path: list[int] = []
    for index in range(draw(st.integers(0, 5))):
        depth = draw(st.integers(0, len(path)))
        parents.append(None if depth == 0 else path[depth - 1])
        del path[depth:]
        path.append(index)
    index_values = st.integers(0, vertex_count - 1) if vertex_count else st.nothing()
    if not in_range:
        index_values = st.integers(-(2**31), 2**31 - 1)
    bones = []
    for parent in parents:
        listed = draw(st.lists(index_values, max_size=3)) if (vertex_count or not in_range) else []
        bones.append(Bone(draw(NAMES), parent, f32(draw, (3,)), f32(draw, (3,)), f32(draw, (3,)),
                          np.array(listed, np.int32)))
    for bone, wanted in zip(bones, bone_flags(bones), strict=False):
        if draw(st.booleans()):
            progeny, sibling = (draw(st.sampled_from([1, 2, -1])) if w else 0 for w in wanted)
            bone.stored_flags = (progeny, sibling)
    return bones


@st.composite
def models(draw, in_range: bool = False) -> Model:
    """A model that decodes fully; ``in_range``: every corner and bone vertex index names a vertex."""
    vertex_count = draw(st.integers(1 if in_range else 0, 6))
    patch_count = draw(st.integers(0, 4))
    corner = st.integers(0, vertex_count - 1) if in_range else st.integers(-(2**31), 2**31 - 1) | st.integers(0, 5)
    corners = draw(hnp.arrays(np.int32, (patch_count, 4), elements=corner))
    patches = Patches(corners, f32(draw, (patch_count, 12, 3)), f32(draw, (patch_count, 16)))
    if patch_count:
        for index in draw(st.sets(st.integers(0, patch_count - 1))):
            patches.textures[index] = draw(textures())
    return Model(
        vertices=f32(draw, (vertex_count, 3)),
        patches=patches,
        bones=draw(bone_trees(vertex_count, in_range)),
        header_id=draw(FOUR_BYTES),
        reserved=draw(FOUR_BYTES),
    )


@st.composite
def tidy_models(draw) -> Model:
    """A valid model with few findings: a flat grid of patches with uneven heights, some textured, and
    a bone tree (a flat list or a chain) splitting its vertices between the bones, or no bones."""
    model = samples.grid(draw(st.integers(1, 4)), draw(st.integers(1, 3)), header_id=draw(FOUR_BYTES))
    vertices = model.vertices.copy()
    vertices[:, 2] = draw(hnp.arrays(np.float32, len(vertices), elements=st.sampled_from([0.0, 0.5, -1.0, 2.0])))
    textured = draw(st.sets(st.integers(0, len(model.patches) - 1), max_size=3))
    images = {i: samples.mixed(draw(st.integers(1, 9)), draw(st.integers(1, 5)), seed=i) for i in textured}
    model = samples.with_textures(
        Model(vertices=vertices, patches=samples.patches_for(vertices, model.patches.corners),
              header_id=model.header_id, reserved=draw(FOUR_BYTES)),
        images,
    )
    bones = draw(st.integers(0, 4))
    if bones:
        model.bones = samples.bones_covering(len(model.vertices), bones, chain=draw(st.booleans()))
    return model


def tied_bones() -> Model:
    """The cube rigged so that the root's vertex count reads two ways with one finding each.

    Read as 7, vertex 1 belongs to no bone (AVA505); read as 8, the next bone's progeny flag (1) is
    vertex 1 and its sibling flag is the first four bytes of its name (AVA501). The tree closes on the
    end id either way.
    """
    model = samples.cube()
    model.bones = [
        Bone(b"root", None, (0, 0, 0), (0, 0, 0), (0, 1, 0), [0, 2, 3, 4, 5, 6, 7]),
        Bone(b"bonename", 0, (1, 0, 0), (0, 0, 0), (0, 1, 0), []),
        Bone(b"leaf", 1, (0, 1, 0), (0, 0, 0), (0, 0, 1), []),
    ]
    return model


PRINTABLE_NAMES = st.binary(min_size=5, max_size=9).map(lambda b: bytes(33 + byte % 94 for byte in b))


@st.composite
def tied_rigs(draw) -> Model:
    """The cube rigged so that its root's vertex count reads two ways, often with as many findings each.

    The root lists every vertex but 1 and is followed by a bone with a child and a printable name of 5
    bytes or more: one vertex more in the root's list reads that bone's progeny flag (1) as vertex 1,
    and its sibling flag from the first bytes of its name (AVA501 instead of AVA505).
    """
    model = samples.cube()
    handles = st.sampled_from([0.0, 1.0, -1.0, 0.5])
    listed = draw(st.permutations([0, 2, 3, 4, 5, 6, 7]))
    bones = [Bone(b"root", None, (0, 0, 0), (0, 0, 0), (0, 1, 0), listed),
             Bone(draw(PRINTABLE_NAMES), 0, (draw(handles), 0, 0), (0, 0, 0), (0, draw(handles), 1), [])]
    for index in range(draw(st.integers(1, 3))):  # the second bone's child, then siblings or a chain
        parent = 1 if index == 0 or draw(st.booleans()) else len(bones) - 1
        bones.append(Bone(draw(PRINTABLE_NAMES), parent, (0, draw(handles), 0), (0, 0, 0), (0, 0, 1), []))
    model.bones = bones
    return model

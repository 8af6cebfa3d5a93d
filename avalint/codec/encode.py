"""Model -> bytes, pure (SPEC §1).

The encoder writes what the model holds and recomputes nothing but the lengths
the layout implies (counts, sizes, bone flags from the tree). Stored texture
chunks and stored bone flags are written as they were, so an untouched decoded
model gives back its input byte for byte; repairs are named fixes, never hidden
here.
"""

from __future__ import annotations

import struct

import numpy as np

from avalint.codec import layout as L
from avalint.model import Bone, Model


def bone_flags(bones: list[Bone]) -> list[tuple[bool, bool]]:
    """(has a first child, has a next sibling) of every bone, from the parents.

    Raises ValueError when the parents do not describe a pre-order (R13): each
    bone's parent must be on the path from a root to the bone before it.
    """
    path: list[int] = []
    has_child = [False] * len(bones)
    has_sibling = [False] * len(bones)
    last_child: dict[int | None, int] = {}
    for index, bone in enumerate(bones):
        parent = bone.parent
        if parent is None:
            path.clear()
        else:
            if not (isinstance(parent, int) and 0 <= parent < index):
                raise ValueError(f"bone {index} has parent {parent!r}; a parent comes before its children")
            while path and path[-1] != parent:
                path.pop()
            if not path:
                raise ValueError(
                    f"bone {index} has parent {parent}, which is not an ancestor of bone {index - 1}: "
                    "bones must be in pre-order (R13)"
                )
            has_child[parent] = True
        previous = last_child.get(parent)
        if previous is not None:
            has_sibling[previous] = True
        last_child[parent] = index
        path.append(index)
    return list(zip(has_child, has_sibling))


def _flag(stored: int | None, wanted: bool) -> int:
    """The stored flag while it says the same as the tree (R13: any non-zero is 1)."""
    if stored is not None and (stored != 0) == wanted:
        return stored
    return int(wanted)


def _patches(model: Model, out: list[bytes]) -> None:
    patches = model.patches
    count = len(patches)
    out.append(struct.pack("<i", count))
    records = np.zeros(count, L.PATCH_DTYPE)
    records["corners"] = patches.corners
    records["controls"] = patches.controls
    records["attributes"] = patches.attributes
    textured = sorted(patches.textures)
    for index in textured:
        texture = patches.textures[index]
        records["width"][index] = texture.width
        records["height"][index] = texture.height
    blob = records.tobytes()
    start = 0
    for index in textured:
        texture = patches.textures[index]
        if (texture.width, texture.height) == (0, 0):
            raise ValueError(f"the texture of patch {index} is 0 x 0, which the format reads as no texture (R8)")
        end = (index + 1) * L.PATCH_SIZE
        out.append(blob[start:end])
        chunk = texture.chunk
        out.append(struct.pack("<i", len(chunk)))
        out.append(chunk)
        start = end
    out.append(blob[start:])


def _bones(model: Model, out: list[bytes]) -> None:
    for bone, (progeny, sibling) in zip(model.bones, bone_flags(model.bones)):
        stored = bone.stored_flags or (None, None)
        out.append(struct.pack("<ii", _flag(stored[0], progeny), _flag(stored[1], sibling)))
        out.append(bone.name + b"\0")
        out.append(bone.translate.astype("<f4").tobytes())
        out.append(bone.rotate.astype("<f4").tobytes())
        out.append(bone.roll.astype("<f4").tobytes())
        out.append(struct.pack("<i", len(bone.vertices)))
        out.append(bone.vertices.astype("<i4").tobytes())


def dumps(model: Model) -> bytes:
    """Encode a model as AVA v1 bytes (SPEC §1)."""
    out: list[bytes] = [model.magic, model.header_id, struct.pack("<i", model.version)]
    vertices = np.ascontiguousarray(model.vertices, "<f4")
    out.append(struct.pack("<i", len(vertices)))
    out.append(vertices.tobytes())
    _patches(model, out)
    out.append(model.reserved)
    _bones(model, out)
    out.append(model.effective_end_id)
    out.append(model.trailing)
    return b"".join(out)

"""Model -> bytes, pure (SPEC §1).

The encoder writes what the model holds and recomputes nothing but the lengths
the layout implies (counts, sizes, bone flags from the tree). Stored texture
chunks and stored bone flags are written as they were, so an untouched decoded
model gives back its input byte for byte; repairs are named fixes, never hidden
here.
"""

from __future__ import annotations

import struct
from bisect import bisect_left
from collections.abc import Callable, Iterable, Iterator

import numpy as np

from avalint.core.errors import ModelError
from avalint.format.codec import layout as L
from avalint.format.codes import DECODE_STOPS
from avalint.format.model import Bone, Model, Patches, Texture


class BoneOrderError(ValueError):
    """The parents do not describe a pre-order (R13); ``index`` is the first bone out of it."""

    def __init__(self, index: int, message: str) -> None:
        super().__init__(message)
        self.index = index


def bone_flags(bones: list[Bone]) -> list[tuple[bool, bool]]:
    """(has a first child, has a next sibling) of every bone, from the parents.

    Raises ``BoneOrderError`` (a ValueError) when the parents do not describe a pre-order (R13): each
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
                raise BoneOrderError(index, f"bone {index} has parent {parent!r}; a parent comes before its children")
            while path and path[-1] != parent:
                path.pop()
            if not path:
                raise BoneOrderError(
                    index,
                    f"bone {index} has parent {parent}, which is not an ancestor of bone {index - 1}: "
                    "bones must be in pre-order (R13)"
                )
            has_child[parent] = True
        previous = last_child.get(parent)
        if previous is not None:
            has_sibling[previous] = True
        last_child[parent] = index
        path.append(index)
    return list(zip(has_child, has_sibling, strict=False))


def _flag(stored: int | None, wanted: bool) -> int:
    """The stored flag while it says the same as the tree (R13: any non-zero is 1)."""
    if stored is not None and (stored != 0) == wanted:
        return stored
    return int(wanted)


PATCH_BLOCK = 1 << 14
"""Patch records built at a time: the encoder's copy of the patch table stays a few MB."""


def _patches(model: Model) -> Iterator[bytes | memoryview]:
    patches = model.patches
    count = len(patches)
    yield struct.pack("<i", count)
    textured = sorted(patches.textures)
    for start in range(0, count, PATCH_BLOCK):
        end = min(count, start + PATCH_BLOCK)
        inside = textured[bisect_left(textured, start):bisect_left(textured, end)]
        yield from _patch_block(patches, start, end, inside)


def _patch_block(patches: Patches, start: int, end: int, textured: list[int]) -> Iterator[bytes | memoryview]:
    """The records of patches ``start`` to ``end``, each textured one followed by its chunk (R7, R8)."""
    records = np.zeros(end - start, L.PATCH_DTYPE)
    records["corners"] = patches.corners[start:end]
    records["controls"] = patches.controls[start:end]
    records["attributes"] = patches.attributes[start:end]
    for index in textured:
        texture = patches.textures[index]
        records["width"][index - start] = texture.width
        records["height"][index - start] = texture.height
    blob = records.view(np.uint8).data  # a memoryview: its slices are written without a copy each
    cut = 0
    for index in textured:
        texture = patches.textures[index]
        if (texture.width, texture.height) == (0, 0):
            raise ValueError(f"the texture of patch {index} is 0 x 0, which the format reads as no texture (R8)")
        stop = (index - start + 1) * L.PATCH_SIZE
        yield blob[cut:stop]
        chunk = texture.chunk
        yield struct.pack("<i", len(chunk))
        yield chunk
        cut = stop
    yield blob[cut:]


def _bones(model: Model) -> Iterator[bytes]:
    for bone, (progeny, sibling) in zip(model.bones, bone_flags(model.bones), strict=False):
        stored = bone.stored_flags or (None, None)
        yield struct.pack("<ii", _flag(stored[0], progeny), _flag(stored[1], sibling))
        yield bone.name + b"\0"
        yield bone.translate.astype("<f4").tobytes()
        yield bone.rotate.astype("<f4").tobytes()
        yield bone.roll.astype("<f4").tobytes()
        yield struct.pack("<i", len(bone.vertices))
        yield bone.vertices.astype("<i4").tobytes()


def sections(model: Model) -> Iterator[bytes | memoryview]:
    """The AVA v1 bytes of a model in file order, a few MB at most a piece: written one by one, a
    large model's encoding is never held whole (``avalint fix`` writes them to its temporary file)."""
    for section in L.SECTIONS:
        yield from _SECTIONS[section](model)


def _header(model: Model) -> Iterator[bytes]:
    yield model.magic
    yield model.header_id
    yield struct.pack("<i", model.version)


def _vertices(model: Model) -> Iterator[bytes | memoryview]:
    vertices = np.ascontiguousarray(model.vertices, "<f4")
    yield struct.pack("<i", len(vertices))
    yield vertices.reshape(-1).view(np.uint8).data


_SECTIONS: dict[str, Callable[[Model], Iterable[bytes | memoryview]]] = {
    "header": _header,
    "vertices": _vertices,
    "patches": _patches,
    "reserved": lambda model: (model.reserved,),
    "bones": _bones,
    "end_id": lambda model: (model.effective_end_id,),
    "trailing": lambda model: (model.trailing,),
}


def dumps(model: Model) -> bytes:
    """Encode a model as AVA v1 bytes (SPEC §1)."""
    return b"".join(sections(model))


# -- what dumps refuses -------------------------------------------------------------
#
# ``validate`` is separate from the encoder: it decides whether the model can be
# written faithfully, and ``avalint.dumps`` calls it before encoding.

_I32 = np.iinfo(np.int32)


def _refuse(pointer: str, field: str, message: str) -> ModelError:
    return ModelError(message, pointer=pointer, field=field)


def _check_bytes(pointer: str, field: str, value: object, size: int | None) -> None:
    if not isinstance(value, bytes):
        raise _refuse(pointer, field, f"{field} must be bytes, not {type(value).__name__}")
    if size is not None and len(value) != size:
        raise _refuse(pointer, field, f"{field} must be {size} bytes, not {len(value)}")


def _check_array(pointer: str, field: str, array: object, shape: tuple[int | None, ...], integer: bool) -> int:
    """The array has the shape (None: any length) and holds values its file type keeps exactly."""
    if not isinstance(array, np.ndarray):
        raise _refuse(pointer, field, f"{field} must be a numpy array, not {type(array).__name__}")
    pairs = zip(array.shape, shape, strict=True) if array.ndim == len(shape) else ()
    if array.ndim != len(shape) or any(want is not None and got != want for got, want in pairs):
        wanted = "(" + ", ".join("N" if want is None else str(want) for want in shape) + ")"
        raise _refuse(pointer, field, f"{field} must have shape {wanted}, not {array.shape}")
    _check_values(pointer, field, array, integer)
    return array.shape[0] if shape else 0


def _check_values(pointer: str, field: str, array: np.ndarray, integer: bool) -> None:
    """The array's values are of the file's type: int32 (``integer``) or float32."""
    if integer:
        if array.dtype.kind not in "iu":
            raise _refuse(pointer, field, f"{field} must hold integers (int32), not {array.dtype}")
        if array.size and (array.min() < _I32.min or array.max() > _I32.max):
            raise _refuse(pointer, field, f"{field} holds values outside int32")
    elif array.dtype != np.float32:
        raise _refuse(
            pointer,
            field,
            f"{field} must be float32 (the file stores f32), not {array.dtype}: use .astype(numpy.float32)",
        )


def _validate_patches(patches: object) -> None:
    if not isinstance(patches, Patches):
        raise _refuse("/patches", "patches", f"patches must be a Patches table, not {type(patches).__name__}")
    count = _check_array("/patches", "patches.corners", patches.corners, (None, 4), True)
    _check_array("/patches", "patches.controls", patches.controls, (count, 12, 3), False)
    _check_array("/patches", "patches.attributes", patches.attributes, (count, 16), False)
    for index, texture in patches.textures.items():
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < count:
            raise _refuse(
                "/patches/textures",
                "patches.textures",
                f"a texture is keyed {index!r}, which is not a patch index (there are {count} patches)",
            )
        pointer = f"/patches/{index}/texture"
        if not isinstance(texture, Texture):
            raise _refuse(
                pointer, "texture", f"the texture of patch {index} is a {type(texture).__name__}, not a Texture"
            )
        if (texture.width, texture.height) == (0, 0):
            raise _refuse(
                pointer, "texture", f"the texture of patch {index} is 0 x 0, which the format reads as no texture (R8)"
            )


def _validate_bones(bones: object) -> None:
    if not isinstance(bones, list):
        raise _refuse("/bones", "bones", f"bones must be a list of Bone, not {type(bones).__name__}")
    for index, bone in enumerate(bones):
        pointer = f"/bones/{index}"
        if not isinstance(bone, Bone):
            raise _refuse(pointer, "bone", f"bone {index} is a {type(bone).__name__}, not a Bone")
        if isinstance(bone.name, str):
            raise _refuse(
                f"{pointer}/name",
                "name",
                f"the name of bone {index} is the str {bone.name!r}; names are bytes: use "
                f"{bone.name.encode('ascii', 'backslashreplace')!r}",
            )
        _check_bytes(f"{pointer}/name", "name", bone.name, None)
        if b"\0" in bone.name:
            raise _refuse(
                f"{pointer}/name",
                "name",
                f"the name of bone {index} holds a NUL byte, which ends a name in the file: {bone.name!r}",
            )
        for part in ("translate", "rotate", "roll"):
            _check_array(f"{pointer}/{part}", part, getattr(bone, part), (3,), False)
        _check_array(f"{pointer}/vertices", "vertices", bone.vertices, (None,), True)
    try:
        bone_flags(bones)
    except BoneOrderError as error:
        raise _refuse(f"/bones/{error.index}/parent", "parent", str(error)) from None


def validate(model: Model, *, partial: bool = False) -> None:
    """Raise ``ModelError`` when ``dumps`` could not write the model faithfully.

    A model whose decoding stopped before the end of its file (AVA103,
    AVA104) is refused unless ``partial``: writing it would silently drop
    what was not decoded. (A wrong magic or version alone loses nothing: the
    file was read to its end and is written back as it was.) The error names
    the field and its RFC 6901 pointer.
    """
    if not isinstance(model, Model):
        raise _refuse("", "model", f"expected a Model, not {type(model).__name__}")
    if not partial and model.stopped:
        failure = next(a for a in model.decoder_anomalies if a.code in DECODE_STOPS)
        raise _refuse(
            failure.pointer,
            "complete",
            f"the model is incomplete ({failure.code}: {failure.message}); writing it would drop what was not "
            "decoded: pass partial=True to write what was",
        )
    _check_bytes("/header/magic", "magic", model.magic, 1)
    _check_bytes("/header/id", "header_id", model.header_id, 4)
    if (
        isinstance(model.version, bool)
        or not isinstance(model.version, (int, np.integer))
        or not _I32.min <= model.version <= _I32.max
    ):
        raise _refuse("/header/version", "version", f"version must be an int32, not {model.version!r}")
    _check_array("/vertices", "vertices", model.vertices, (None, 3), False)
    _validate_patches(model.patches)
    _check_bytes("/reserved", "reserved", model.reserved, 4)
    _validate_bones(model.bones)
    if model.end_id is not None:
        _check_bytes("/end_id", "end_id", model.end_id, 4)
    _check_bytes("/trailing", "trailing", model.trailing, None)

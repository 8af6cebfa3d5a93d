"""What a safe fix must keep: the content of a model (SPEC §2), compared before and after a fix.

``content_difference`` says what differs between two models, or None;
``Content`` holds what the comparison needs of the model from before a fix
(its large arrays as digests when the fixed bytes are held in a store), so
that the two models are never both held while the new one is checked.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from avalint.analysis.facts import repack_losses
from avalint.format.model import Bone, Model, Texture, same_bits


def _texture_difference(index: int, a, b) -> str | None:
    pointer = f"/patches/{index}/texture"
    if (a.width, a.height) != (b.width, b.height):
        return f"{pointer} is {a.width} x {a.height}, then {b.width} x {b.height}"
    if a.stored and b.stored and a.chunk == b.chunk:
        return None
    for texture, when in ((a, "before"), (b, "after")):
        losses = repack_losses(texture)
        if losses:
            # Its pixels are not all the chunk says (made up, dropped or clipped): the bytes are the content.
            held = ", ".join(sorted(losses))
            return f"{pointer}: the chunk changed, and {when} the fix its pixels were not all it held ({held})"
    if a.has_pixels and b.has_pixels:
        if not np.array_equal(a.pixels, b.pixels):
            changed = int(np.count_nonzero((a.pixels != b.pixels).any(axis=2)))
            return f"{pointer}: {changed} pixels differ"
        return None
    return None if a.chunk == b.chunk else f"{pointer}: the undecodable chunk changed"


def content_difference(a: Model, b: Model) -> str | None:
    """What differs in the content a safe fix keeps (SPEC §2), or None.

    Content is the header fields, the vertices, each patch's corners, controls
    and attributes, every texture's pixels (a stored chunk's bytes when its
    pixels are not all it holds: it cannot be decoded, or is truncated, has
    slack or an overrun no reading repairs), the bones' names, parents, transforms and vertex sets, and
    any trailing data. Packing, bone flags, the end id and the order and
    repetition of a bone's vertices are not content.
    """
    return Content(a).difference(b)


_HEADER_FIELDS = ("magic", "header_id", "version", "reserved", "trailing")
_PATCH_PARTS = ("corners", "controls", "attributes")


@dataclass(frozen=True)
class _Digest:
    """An array known by its shape, dtype and the SHA-256 of its bytes (in C order)."""

    shape: tuple[int, ...]
    dtype: np.dtype
    value: bytes

    @classmethod
    def of(cls, array: np.ndarray) -> _Digest:
        raw = np.ascontiguousarray(array).reshape(-1).view(np.uint8)
        return cls(array.shape, array.dtype, hashlib.sha256(raw.data).digest())

    def matches(self, array: np.ndarray) -> bool:
        """Bit for bit the array digested, as ``same_bits`` compares two arrays."""
        return (self.shape, self.dtype) == (array.shape, array.dtype) and self == _Digest.of(array)


def _same(kept: np.ndarray | _Digest, array: np.ndarray) -> bool:
    return kept.matches(array) if isinstance(kept, _Digest) else same_bits(kept, array)


class Content:
    """The content of a model (``content_difference``), to compare with a model after a fix.

    With ``digests``, the vertices and the patches' corners, controls and attributes are kept as
    digests, not arrays: the model itself need not be held while the model after the fix is decoded
    and checked. The textures (their chunks; pixels are decoded only while compared) and the bones
    are kept as they are.
    """

    def __init__(self, model: Model, *, digests: bool = False) -> None:
        keep = _Digest.of if digests else np.asarray
        self.fields = {name: getattr(model, name) for name in _HEADER_FIELDS}
        self.vertex_count, self.vertices = len(model.vertices), keep(model.vertices)
        patches = model.patches
        self.patch_count = len(patches)
        self.parts = {part: keep(getattr(patches, part)) for part in _PATCH_PARTS}
        self.textures = dict(patches.textures)
        self.bones = list(model.bones)

    def difference(self, b: Model) -> str | None:
        """What differs from the content of ``b``, or None (``content_difference``)."""
        for name in _HEADER_FIELDS:
            if self.fields[name] != getattr(b, name):
                return f"the {name.replace('_', ' ')} changed"
        if not _same(self.vertices, b.vertices):
            return f"the vertices changed ({self.vertex_count} -> {len(b.vertices)} vertices)"
        pb = b.patches
        if self.patch_count != len(pb):
            return f"the patch count changed ({self.patch_count} -> {len(pb)})"
        for part in _PATCH_PARTS:
            if not _same(self.parts[part], getattr(pb, part)):
                return f"the patches' {part} changed"
        return self._textures_difference(pb.textures) or self._bones_difference(b.bones)

    def _textures_difference(self, textures: dict[int, Texture]) -> str | None:
        if self.textures.keys() != textures.keys():
            return "the set of textured patches changed"
        for index in sorted(self.textures):
            before, after = self.textures[index], textures[index]
            difference = _texture_difference(index, before, after)
            # One texture's pixels at a time: compared, they are decoded again only if asked for.
            before.release_pixels()
            after.release_pixels()
            if difference is not None:
                return difference
        return None

    def _bones_difference(self, bones: list[Bone]) -> str | None:
        if len(self.bones) != len(bones):
            return f"the bone count changed ({len(self.bones)} -> {len(bones)})"
        first = _first_differing_bone(self.bones, bones)
        if first is None:
            return None
        for index in range(first, len(bones)):
            difference = _bone_difference(index, self.bones[index], bones[index])
            if difference is not None:
                return difference
        return None


def _bone_difference(index: int, x: Bone, y: Bone) -> str | None:
    if x.name != y.name or x.parent != y.parent:
        return f"/bones/{index}: name or parent changed"
    for part in ("translate", "rotate", "roll"):
        if not same_bits(getattr(x, part), getattr(y, part)):
            return f"/bones/{index}/{part} changed"
    if not np.array_equal(np.unique(x.vertices), np.unique(y.vertices)):
        return f"/bones/{index}/vertices: the set of vertices changed"
    return None


def _first_differing_bone(a: list[Bone], b: list[Bone]) -> int | None:
    """The first bone (of as many in ``a`` as in ``b``) that may have changed, or None when none did:
    worked out over all bones at once (100 000 bones compared one by one take seconds), so that
    ``_bone_difference`` need only be asked from there. 0 for transforms that are not float32 (3,)."""
    if not a:
        return None
    ta, tb = _bone_bits(a), _bone_bits(b)
    if ta is None or tb is None:
        return 0
    found = [index for index, (x, y) in enumerate(zip(a, b, strict=True)) if x.name != y.name or x.parent != y.parent]
    rows = np.flatnonzero((ta != tb).any(axis=1))
    lists = _first_changed_list(a, b)  # a bone whose list is the same has the same set
    found += [int(rows[0])] if len(rows) else []
    found += [] if lists is None else [lists]
    return min(found) if found else None


def _bone_bits(bones: list[Bone]) -> np.ndarray | None:
    """The bits of each bone's translate, rotate and roll, one row of 9 a bone; None unless all are float32 (3,)."""
    parts = [part for bone in bones for part in (bone.translate, bone.rotate, bone.roll)]
    if any(not isinstance(part, np.ndarray) or part.dtype != np.float32 or part.shape != (3,) for part in parts):
        return None
    return np.array(parts).reshape(len(bones), 9).view(np.uint32)


def _first_changed_list(a: list[Bone], b: list[Bone]) -> int | None:
    """The first bone whose list of vertices is not the same in ``a`` and ``b``, or None."""
    counts_a = np.array([len(bone.vertices) for bone in a], np.int64)
    counts_b = np.array([len(bone.vertices) for bone in b], np.int64)
    unequal = np.flatnonzero(counts_a != counts_b)
    before = int(unequal[0]) if len(unequal) else len(a)  # the bones before it have as many vertices in both
    ends = np.cumsum(counts_a[:before])
    size = int(ends[-1]) if before else 0
    flat_a = np.concatenate([bone.vertices for bone in a])[:size]
    flat_b = np.concatenate([bone.vertices for bone in b])[:size]
    differ = np.flatnonzero(flat_a != flat_b)
    if len(differ):
        return int(np.searchsorted(ends, differ[0], side="right"))
    return before if before < len(a) else None

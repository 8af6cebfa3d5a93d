"""RFC 6901 pointers into the decoded model, and where they stand in the file (SPEC §3)."""

from __future__ import annotations

from avalint.format.codec import layout as L
from avalint.format.codec.rle import CHANNELS
from avalint.format.model import Model

_GROUP = {name: L.BONE_TRANSFORM_OFFSETS[name] for name in ("translate", "rotate", "roll")}
_AT = L.PATCH_FIELD_OFFSETS
# A patch's array fields: their elements by name (R6, R7), or None for the corners (by number, R5).
_ELEMENT_INDEX = {"corners": None, "controls": L.CONTROL_INDEX, "attributes": L.ATTRIBUTE_INDEX}


def locate(model: Model, pointer: str) -> tuple[int | None, int | None]:
    """(offset, length) of the bytes a pointer names, or (None, None) when unknown."""
    layout = model.layout
    if layout is None:
        return None, None
    parts = pointer.split("/")[1:]
    try:
        return _locate(model, layout, parts)
    except (IndexError, KeyError, ValueError, TypeError):
        return None, None


def _locate(model, layout, parts):
    head = parts[0] if parts else ""
    locator = _SECTIONS.get(head)
    return (None, None) if locator is None else locator(model, layout, parts[1:])


def _header(model, layout, rest):
    field = rest[0] if rest else None
    return {None: (0, L.HEADER_SIZE), "magic": (0, 1), "id": (1, 4), "version": (5, 4)}[field]


def _vertices(model, layout, rest):
    if not rest:
        return layout.vertex_count_offset, 4
    index = int(rest[0])
    if not 0 <= index < len(model.vertices):
        return None, None
    offset = layout.vertices_offset + L.VERTEX_SIZE * index
    if len(rest) > 1:
        return offset + 4 * "xyz".index(rest[1]), 4
    return offset, L.VERTEX_SIZE


def _patches(model, layout, rest):
    if not rest:
        return layout.patch_count_offset, 4
    return _locate_patch(model, layout, int(rest[0]), rest[1:])


def _bones(model, layout, rest):
    return _locate_bone(layout, int(rest[0]), rest[1:]) if rest else (None, None)


def _trailing(model, layout, rest):
    if layout.trailing_offset is None:
        return None, None
    return layout.trailing_offset, layout.size - layout.trailing_offset


def _locate_patch(model, layout, index, rest):
    if not 0 <= index < len(layout.patch_offsets):
        return None, None
    base = int(layout.patch_offsets[index])
    texture = model.patches.textures.get(index)
    if not rest:
        return base, L.PATCH_SIZE + (4 + len(texture.chunk) if texture is not None and texture.stored else 0)
    field = rest[0]
    if field in _ELEMENT_INDEX:
        start, whole = base + _AT[field], L.PATCH_FIELD_SIZES[field]
        if len(rest) == 1:
            return start, whole
        names = _ELEMENT_INDEX[field]
        size = whole // (4 if names is None else len(names))
        return start + size * (int(rest[1]) if names is None else names[rest[1]]), size
    if field == "texture":
        return _locate_texture(texture, base, layout.texture_size_offsets.get(index), rest[1:])
    return None, None


def _locate_texture(texture, base, size_offset, rest):
    """``/patches/N/texture[/width|/height|/size|/rows/y[/channel]]`` of the patch record at ``base``."""
    sub = rest[0] if rest else None
    if sub in ("width", "height"):
        return base + _AT[sub], 4
    if size_offset is None:
        return (base + _AT["width"], 8) if sub is None else (None, None)
    if sub is None:
        return base + _AT["width"], 12 + len(texture.chunk)
    if sub == "size":
        return size_offset, 4
    if sub == "rows" and len(rest) > 1:
        return _locate_rows(texture.scan, size_offset, rest[1:])
    return None, None


def _locate_rows(scan, size_offset, rest):
    """rows/<pixel row y>/<channel>: channel row 4·y + c (R10); without a channel, all four."""
    y = int(rest[0])
    first = 4 * y + (CHANNELS.index(rest[1]) if len(rest) > 1 else 0)
    last = first + (1 if len(rest) > 1 else 4)
    if scan is None or y < 0 or not first < len(scan.row_offsets):
        return None, None
    start = int(scan.row_offsets[first])
    end = int(scan.row_offsets[last]) if last < len(scan.row_offsets) else scan.consumed
    return size_offset + 4 + start, max(end - start, 0) or None


def _locate_bone(layout, index, rest):
    if not 0 <= index < len(layout.bones):
        return None, None
    bone = layout.bones[index]
    if not rest:
        return bone.offset, bone.end - bone.offset
    field = rest[0]
    if field == "progeny":
        return bone.offset, 4
    if field == "sibling":
        return bone.offset + 4, 4
    if field == "name":
        return bone.name_offset, bone.name_length
    if field in _GROUP:
        offset = bone.transform_offset + _GROUP[field]
        if len(rest) > 1:
            return offset + 4 * "xyz".index(rest[1]), 4
        return offset, 12
    if field == "vertices":
        if len(rest) == 1:
            return bone.count_offset, 4 + 4 * bone.vertex_count
        k = int(rest[1])
        if not 0 <= k < bone.vertex_count:
            return None, None
        return bone.vertices_offset + 4 * k, 4
    return None, None


# Each section's locator, by the root of its pointers (``layout.SECTIONS``).
_SECTIONS = {
    "header": _header,
    "vertices": _vertices,
    "patches": _patches,
    "reserved": lambda model, layout, rest: (layout.reserved_offset, L.RESERVED_SIZE),
    "bones": _bones,
    "end_id": lambda model, layout, rest: (layout.end_id_offset, L.END_ID_SIZE),
    "trailing": _trailing,
}

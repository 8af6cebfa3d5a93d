"""Fields of a damaged file, read from what the decoder returned (salvage, SPEC §9).

Small readers the count search, the cut and the verification of salvage share:
an i32 at an offset, the layout of a decoded model, where decoding stopped, the
value a count field holds.
"""

from __future__ import annotations

import struct

from avalint.analysis.registry import decode_stops
from avalint.core.errors import VerificationError
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.model import Anomaly, Bone, Layout, Model


def i32(data: bytes, offset: int) -> int:
    """The little-endian i32 at ``offset``."""
    return int.from_bytes(data[offset:offset + 4], "little", signed=True)


def index_of(pointer: str) -> int:
    """The record index a pointer names: 3 for ``/bones/3/vertices``."""
    return int(pointer.split("/")[2])


def layout_of(model: Model) -> Layout:
    """The layout of a decoded model (salvage reads only what ``loads`` returns)."""
    if model.layout is None:
        raise ValueError("salvage reads decoded models only")
    return model.layout


def known(offset: int | None) -> int:
    """A layout offset the decoder reached (it reads the fields in file order)."""
    if offset is None:
        raise ValueError("salvage asked for the offset of a field the decoder did not reach")
    return offset


def stored_flags(bone: Bone) -> tuple[int, int]:
    """R13: the flags as the file stores them (a decoded bone keeps them)."""
    if bone.stored_flags is None:
        raise ValueError("salvage reads decoded bones only")
    return bone.stored_flags


def stop_of(model: Model) -> Anomaly | None:
    """The finding decoding stopped at, if it stopped."""
    stops = decode_stops()
    return next((a for a in reversed(model.decoder_anomalies) if a.code in stops), None)


def record_ends(model: Model) -> list[tuple[int, int]]:
    """(start, end) of every patch record the decoder read, texture chunk included (R8)."""
    layout, textures = layout_of(model), model.patches.textures
    spans = []
    for index, start in enumerate(layout.patch_offsets.tolist()):
        end = start + L.PATCH_SIZE
        if index in textures:
            end += L.TEXTURE_SIZE_FIELD + len(textures[index].chunk)
        spans.append((start, end))
    return spans


def pending_after(model: Model, bones: int) -> int:
    """R13: subtrees still to read after the first ``bones`` records (1 before any)."""
    pending = 1
    for bone in model.bones[:bones]:
        progeny, sibling = stored_flags(bone)
        pending += (progeny != 0) + (sibling != 0) - 1
    return pending


def with_i32(data: bytes, offset: int, value: int) -> bytes:
    """The bytes with the i32 at ``offset`` set to ``value``."""
    out = bytearray(data)
    struct.pack_into("<i", out, offset, value)
    return bytes(out)


def offset_of(anomaly: Anomaly) -> int:
    """The offset of a stop that names a field (every AVA104 does)."""
    if anomaly.offset is None:
        raise ValueError(f"{anomaly.code} at {anomaly.pointer} has no offset")
    return anomaly.offset


def stored_value(stop: Anomaly) -> int:
    """The value an AVA104 count field holds, as the decoder read it."""
    return int(stop.details["value"])


def decoded_fully(out: bytes, max_pixels: int, model: Model | None = None) -> Model:
    """The model of bytes salvage made (``model`` when it was decoded from them already);
    ``VerificationError`` when they do not decode fully."""
    model = loads(out, max_texture_pixels=max_pixels) if model is None else model
    failures = model.decode_failures
    if failures:
        raise VerificationError(
            "salvage", f"salvage wrote bytes that do not decode: {failures[0].code} {failures[0].message}"
        )
    return model

"""Salvage of a cut file (SPEC §9): keep every complete record, byte for byte, and close the file.

The vertices read completely, the patch records that are complete (texture
chunk included) and whose corners index kept vertices, and the bone records
that are complete are kept; the partial record and what follows are dropped;
the bone tree is closed after the kept bones (the flags promising a dropped
record become 0), and the reserved field (zeros if it was lost) and an end id
equal to the header id are written. The result is verified before it is
returned, whatever wrote it: ``cut_file`` takes the writer of the bytes as a
parameter (``CutPlan.encode`` by default), so that a writer that gets them
wrong is seen to be refused.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from avalint.core.errors import VerificationError
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.encode import bone_flags
from avalint.format.model import Anomaly, Model
from avalint.repair.salvage_fields import (
    decoded_fully,
    i32,
    index_of,
    known,
    layout_of,
    offset_of,
    record_ends,
    stored_flags,
    stored_value,
    with_i32,
)
from avalint.repair.salvage_report import Counts


@dataclass(frozen=True)
class Cut:
    """A cut file rebuilt: its bytes, the records kept and dropped, the fields written anew, and notes."""

    data: bytes
    kept: Counts
    dropped: Counts
    rewritten: tuple[str, ...]
    notes: tuple[str, ...]


def cut_file(
    data: bytes, model: Model, stop: Anomaly, at_count: bool, max_pixels: int, encode: Writer | None = None
) -> Cut:
    """The file cut where decoding stopped (``stop``), verified.

    ``at_count``: a count the file contradicts is not trusted and the file is
    cut at it; otherwise the records that fit before the end are kept.
    ``encode`` writes the bytes the plan describes (None: ``CutPlan.encode``);
    what it writes is verified all the same (``VerificationError`` when it is
    not the plan's file).
    """
    plan, lost, cut = _cut(data, model, stop, at_count, max_pixels)
    notes = ("complete patch records were dropped: their corners index vertices the file does not keep",) \
        if lost.bytes else ()
    out = (encode or CutPlan.encode)(plan, data)
    _verify_cut(out, data, plan, max_pixels)
    kept_bytes = cut - lost.bytes
    textures = sum(_textured(data, start) for start, _ in plan.patches)
    kept = Counts(plan.vertex_count, len(plan.patches), textures, len(plan.bones), kept_bytes)
    dropped = replace(lost, bytes=len(data) - kept_bytes)
    return Cut(out, kept, dropped, tuple(_cut_rewrites(data, model, plan)), notes)


@dataclass
class CutPlan:
    """The input spans a cut file keeps, and what is written anew around them: the header id (also
    the end id), the vertices (``vertex_count`` from ``vertices_offset``), the ``(start, end)`` of each
    patch and bone record kept, the reserved field (None: lost, written as zeros) and the flags of each
    kept bone once the tree is closed after them."""

    header_id: bytes
    vertices_offset: int = L.HEADER_SIZE + L.COUNT_SIZE
    vertex_count: int = 0
    patches: list[tuple[int, int]] = field(default_factory=list)  # (start, end) of each kept record
    reserved: bytes | None = None
    bones: list[tuple[int, int]] = field(default_factory=list)
    flags: list[tuple[int, int]] = field(default_factory=list)  # flags written for each kept bone

    def encode(self, data: bytes) -> bytes:
        """The cut file: the spans of ``data`` (the damaged input) it keeps, and what is written anew."""
        out = [L.MAGIC, self.header_id, struct.pack("<ii", L.VERSION, self.vertex_count)]
        out.append(data[self.vertices_offset:self.vertices_offset + L.VERTEX_SIZE * self.vertex_count])
        out.append(struct.pack("<i", len(self.patches)))
        out.extend(data[start:end] for start, end in self.patches)
        out.append(self.reserved if self.reserved is not None else bytes(L.RESERVED_SIZE))
        for (start, end), flags in zip(self.bones, self.flags, strict=False):
            out.append(struct.pack("<ii", *flags))
            out.append(data[start + L.BONE_FLAGS_SIZE:end])
        out.append(self.header_id)
        return b"".join(out)


Writer = Callable[[CutPlan, bytes], bytes]  # the bytes of a cut file from its plan and the damaged input


def _closing_flags(model: Model, kept: int) -> list[tuple[int, int]]:
    """The flags of the first ``kept`` bones once the tree is closed after them.

    A stored flag is kept while it says what the closed tree says (R13: any
    non-zero value is 1); a flag promising a record that was dropped becomes 0.
    """
    bones = model.bones[:kept]
    return [
        (_closing_flag(progeny, has_child), _closing_flag(sibling, has_sibling))
        for (progeny, sibling), (has_child, has_sibling) in zip(
            map(stored_flags, bones), bone_flags(bones), strict=True
        )
    ]


def _closing_flag(stored: int, wanted: bool) -> int:
    return stored if (stored != 0) == wanted else int(wanted)


def _textured(data: bytes, record: int) -> bool:
    """R8: the record at ``record`` carries a texture chunk."""
    dimensions = (record + L.PATCH_FIELD_OFFSETS["width"], record + L.PATCH_FIELD_OFFSETS["height"])
    return tuple(i32(data, at) for at in dimensions) != (0, 0)


def _cut_rewrites(data: bytes, model: Model, plan: CutPlan) -> list[str]:
    """The fields a cut file gets anew: the reserved field if lost, closing flags, the end id."""
    rewritten = [] if plan.reserved is not None else ["/reserved: lost, written as 00000000"]
    for index, ((start, _), flags) in enumerate(zip(plan.bones, plan.flags, strict=False)):
        for (name, at), new in zip(L.BONE_FLAGS_OFFSETS.items(), flags, strict=False):
            old = i32(data, start + at)
            if old != new:
                rewritten.append(f"/bones/{index}/{name}: {old} -> {new} (the tree is closed after the kept bones)")
    rewritten.append(f"/end_id: written as the header id {model.header_id.hex()}")
    return rewritten


def _cut(data: bytes, model: Model, stop: Anomaly, at_count: bool, max_pixels: int) -> tuple[CutPlan, Counts, int]:
    """A file cut where decoding stopped: (plan, records dropped, offset of the cut).

    ``at_count``: a count the file contradicts is not trusted, the file is cut
    at it; otherwise the records that fit before the end are kept.
    """
    plan = CutPlan(model.header_id)
    pointer = stop.pointer
    trusted = stop.code == "AVA104" and not at_count  # a cut file: the count is right, the bytes ran out
    if pointer == "/vertices":
        return _cut_in_vertices(data, plan, stop, trusted)
    plan.vertex_count = len(model.vertices)
    spans, declared, cut = _patch_spans(data, model, stop, trusted, max_pixels)
    inside = [_corners_inside(data, start, plan.vertex_count) for start, _ in spans]
    plan.patches = [span for span, ok in zip(spans, inside, strict=True) if ok]
    lost = [span for span, ok in zip(spans, inside, strict=True) if not ok]
    lost_bytes = sum(end - start for start, end in lost)
    lost_textures = sum(_textured(data, start) for start, _ in lost)
    if pointer.startswith("/patches"):
        patches = None if declared is None else declared - len(spans) + len(lost)
        textures = lost_textures + pointer.endswith("/texture/size")
        return plan, Counts(0, patches, textures, None, lost_bytes), cut
    if pointer == "/reserved":
        return plan, Counts(0, len(lost), lost_textures, None, lost_bytes), offset_of(stop)
    cut = _keep_bones(model, plan, stop)
    return plan, Counts(0, len(lost), lost_textures, int(pointer != "/end_id"), lost_bytes), cut


def _cut_in_vertices(data: bytes, plan: CutPlan, stop: Anomaly, trusted: bool) -> tuple[CutPlan, Counts, int]:
    """A file cut in its vertices keeps those read whole; a vertex count it contradicts keeps none."""
    if not trusted:
        return plan, Counts(None, None, None, None), L.HEADER_SIZE
    plan.vertex_count = (len(data) - plan.vertices_offset) // L.VERTEX_SIZE
    dropped = Counts(stored_value(stop) - plan.vertex_count, None, None, None)
    return plan, dropped, plan.vertices_offset + L.VERTEX_SIZE * plan.vertex_count


def _patch_spans(
    data: bytes, model: Model, stop: Anomaly, trusted: bool, max_pixels: int
) -> tuple[list[tuple[int, int]], int | None, int]:
    """The complete patch records of a cut file, the patch count it declares (None when not trusted),
    and where the records end."""
    layout = layout_of(model)
    if stop.pointer == "/patches":
        if not trusted:
            return [], None, offset_of(stop)
        spans, cut = _fitting_records(data, offset_of(stop), max_pixels)
        return spans, stored_value(stop), cut
    count_offset = known(layout.patch_count_offset)
    spans = record_ends(model)
    return spans, i32(data, count_offset), spans[-1][1] if spans else count_offset + L.COUNT_SIZE


def _keep_bones(model: Model, plan: CutPlan, stop: Anomaly) -> int:
    """Keep the reserved field and the bones read whole, the tree closed after them: where they end."""
    layout, pointer = layout_of(model), stop.pointer
    plan.reserved = model.reserved
    kept = index_of(pointer) if pointer.startswith("/bones/") else len(model.bones)
    plan.bones = [(bone.offset, bone.end) for bone in layout.bones[:kept]]
    plan.flags = _closing_flags(model, kept)
    if pointer == "/end_id":
        return offset_of(stop)
    if kept < len(layout.bones):
        return layout.bones[kept].offset
    return plan.bones[-1][1] if plan.bones else known(layout.reserved_offset) + L.RESERVED_SIZE


def _corners_inside(data: bytes, record: int, vertex_count: int) -> bool:
    corners = np.frombuffer(data, "<i4", 4, record)
    return bool(corners.min() >= 0 and corners.max() < vertex_count)


def _fitting_records(data: bytes, count_offset: int, max_pixels: int) -> tuple[list[tuple[int, int]], int]:
    """The complete patch records after a count too large for a cut file: the decoder reads them
    with the count set to as many as the bytes could hold."""
    fit = (len(data) - count_offset - L.COUNT_SIZE) // L.PATCH_SIZE
    model = loads(with_i32(data, count_offset, fit), max_texture_pixels=max_pixels)
    spans = record_ends(model)
    return spans, spans[-1][1] if spans else count_offset + L.COUNT_SIZE

# -- verification -------------------------------------------------------------------------


def _verify_cut(out: bytes, data: bytes, plan: CutPlan, max_pixels: int) -> None:
    """The output decodes fully and holds every kept record as the input holds it."""
    model = decoded_fully(out, max_pixels)
    layout = layout_of(model)
    start, length = plan.vertices_offset, L.VERTEX_SIZE * plan.vertex_count
    if len(model.vertices) != plan.vertex_count or out[start : start + length] != data[start : start + length]:
        raise VerificationError("salvage", "salvage did not keep the vertices byte for byte")
    spans = record_ends(model)
    if len(spans) != len(plan.patches) or any(
        out[a:b] != data[c:d] for (a, b), (c, d) in zip(spans, plan.patches, strict=False)
    ):
        raise VerificationError("salvage", "salvage did not keep the patch records byte for byte")
    if len(layout.bones) != len(plan.bones) or any(
        out[bone.offset + 8 : bone.end] != data[c + 8 : d]
        for bone, (c, d) in zip(layout.bones, plan.bones, strict=False)
    ):
        raise VerificationError("salvage", "salvage did not keep the bone records byte for byte")
    if model.trailing or model.effective_end_id != model.header_id or model.header_id != plan.header_id:
        raise VerificationError("salvage", "salvage did not close the file on its header id")



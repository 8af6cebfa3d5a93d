"""Bytes -> model, for any input (SPEC §1, §7).

The decoder never raises on file content: every anomaly is recorded with its
byte offset and RFC 6901 pointer, and decoding stops only where the bytes no
longer say what comes next (AVA103, AVA104). No allocation is sized from a
count before the count has been checked against the bytes that remain.
"""

from __future__ import annotations

import struct

import numpy as np

from avalint.core.limits import DEFAULT_MAX_TEXTURE_PIXELS
from avalint.format import codes
from avalint.format.codec import layout as L
from avalint.format.codec.anomaly import Anomaly
from avalint.format.model import Bone, BoneLayout, Layout, Model, Patches, Texture


class _Stop(Exception):
    """Decoding cannot go on; the anomaly saying why is already recorded."""


# The fields of a patch record in file order: field, pointer prefix, element names (R5–R8).
_PATCH_POINTERS = (
    ("corners", "corners", ("0", "1", "2", "3")),
    ("controls", "controls", L.CONTROL_NAMES),
    ("attributes", "attributes", L.ATTRIBUTE_NAMES),
    ("width", "texture", ("width",)),
    ("height", "texture", ("height",)),
)


def _patch_field(offset_in_record: int) -> tuple[str, int, int]:
    """(pointer suffix, field start, field length) of a byte inside a patch record."""
    for field, prefix, elements in reversed(_PATCH_POINTERS):
        start = L.PATCH_FIELD_OFFSETS[field]
        if offset_in_record >= start:
            size = L.PATCH_FIELD_SIZES[field] // len(elements)
            k = (offset_in_record - start) // size
            return f"{prefix}/{elements[k]}", start + size * k, size
    raise ValueError(offset_in_record)  # unreachable: the first field starts at 0


_BONE_FIELDS = tuple((name, at, size) for name, (at, size) in L.BONE_FLAGS_FIELDS.items())  # progeny, sibling
_COUNT_AT = L.BONE_TRANSFORM_OFFSETS["count"]  # 36: the vertex count after the 9 transform floats (R13)
_TRANSFORM_FIELDS = tuple(
    (f"{group}/{axis}", L.BONE_TRANSFORM_OFFSETS[group] + 4 * a, 4)
    for group in ("translate", "rotate", "roll")
    for a, axis in enumerate("xyz")
) + (("vertices", _COUNT_AT, 4),)


_PROBE_MAX = 4096
# A patch record's texture width and height as one word (``_patch_run``).
_SIZE_PAIR = np.dtype({"names": ["pair"], "formats": ["<u8"], "offsets": [L.PATCH_FIELD_OFFSETS["width"]],
                       "itemsize": L.PATCH_SIZE})
assert L.PATCH_FIELD_OFFSETS["height"] == L.PATCH_FIELD_OFFSETS["width"] + 4


class _PatchColumns:
    """The patch table being filled: the model's column arrays plus record offsets."""

    def __init__(self, capacity: int) -> None:
        self.corners = np.empty((capacity, 4), np.int32)
        self.controls = np.empty((capacity, 12, 3), np.float32)
        self.attributes = np.empty((capacity, 16), np.float32)
        self.offsets = np.empty(capacity, np.int64)

    def store(self, index: int, view: np.ndarray, offset: int) -> None:
        end = index + len(view)
        self.corners[index:end] = view["corners"]
        self.controls[index:end] = view["controls"]
        self.attributes[index:end] = view["attributes"]
        self.offsets[index:end] = offset + L.PATCH_SIZE * np.arange(len(view), dtype=np.int64)

    def patches(self, count: int, textures: dict[int, Texture]) -> Patches:
        return Patches(self.corners[:count], self.controls[:count], self.attributes[:count], textures)


_FLAGS = struct.Struct("<ii")  # R13: progeny, sibling
_COUNT = struct.Struct("<i")


def _built_bones(data: bytes, records: list) -> tuple[list[Bone], list[BoneLayout]]:
    """The bones of ``records`` ((start, name end, vertex count, parent, progeny, sibling) each), with
    their transforms and vertex lists gathered from ``data`` in one step each."""
    starts, name_ends, counts, parents, progeny, sibling = zip(*records, strict=True)
    raw = np.frombuffer(data, np.uint8)
    transform_at = np.array(name_ends, np.int64) + 1
    # Gathered copies: views of the file would keep all of its bytes alive with the model.
    transforms = raw[transform_at[:, None] + np.arange(_COUNT_AT)].view("<f4").astype(np.float32).reshape(-1, 3, 3)
    count = np.array(counts, np.int64)
    ends = np.cumsum(count)
    vertices = _bone_vertex_indices(data, transform_at + L.BONE_TRANSFORM_SIZE, count, int(ends[-1]))
    empty = vertices[:0]
    lists = [vertices[end - n:end] if n else empty for n, end in zip(counts, ends.tolist(), strict=True)]
    names = [data[start + L.BONE_FLAGS_SIZE:name_end] for start, name_end in zip(starts, name_ends, strict=True)]
    bones = list(map(
        _decoded_bone, names, parents, transforms[:, 0], transforms[:, 1], transforms[:, 2], lists,
        zip(progeny, sibling, strict=True),
    ))
    name_lengths = [end - start - L.BONE_FLAGS_SIZE + 1 for start, end in zip(starts, name_ends, strict=True)]
    return bones, list(map(BoneLayout, starts, name_lengths, counts))


def _bone_vertex_indices(data: bytes, starts: np.ndarray, count: np.ndarray, total: int) -> np.ndarray:
    """(total,) int32: every bone's vertex indices, bone after bone, read from ``starts`` (the byte
    offset of each bone's list, ``count`` entries each).

    A list starts wherever its bone's name ends, so at any of four byte alignments: the entries of
    each alignment are gathered from the file seen as 4-byte words from that alignment (a view, no
    copy), with one index per entry, never one per byte.
    """
    first = np.repeat(starts, count)
    first += 4 * (np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(count) - count, count))
    vertices = np.empty(total, np.int32)
    residue = (first & 3).astype(np.int8)
    for alignment in range(4):
        chosen = residue == alignment
        if chosen.any():
            words = np.frombuffer(data, "<i4", (len(data) - alignment) // 4, alignment)
            vertices[chosen] = words[(first[chosen] - alignment) >> 2]
    return vertices


_BONE_FIELD_NAMES = ("name", "parent", "translate", "rotate", "roll", "vertices", "stored_flags")


def _decoded_bone(*values) -> Bone:
    """A ``Bone`` of fields already as ``Bone.__post_init__`` makes them (bytes without a NUL, float32 (3,)
    and int32 (n,) arrays, in ``_BONE_FIELD_NAMES`` order): a file of 100 000 bones skips as many checks."""
    bone = Bone.__new__(Bone)
    bone.__dict__.update(zip(_BONE_FIELD_NAMES, values, strict=True))
    return bone


class _Decoder:
    def __init__(self, data: bytes, max_texture_pixels: int) -> None:
        self.data = data
        self.size = len(data)
        self.pos = 0
        self.max_texture_pixels = max_texture_pixels
        self.anomalies: list[Anomaly] = []
        self.layout = Layout(size=self.size)
        self.model = Model(decoder_anomalies=self.anomalies, layout=self.layout)

    # -- recording -------------------------------------------------------------
    def note(
        self, code: codes.Code, pointer: str, offset: int, length: int | None, context: dict | None = None, **details
    ) -> None:
        """Record what was seen: the numbers, which ``avalint.format.messages`` words."""
        self.anomalies.append(Anomaly(code.code, pointer, offset, length, details, context or {}))

    def remaining(self) -> int:
        return self.size - self.pos

    def eof(self, pointer: str, field_offset: int, field_length: int) -> None:
        """AVA103 for the field at ``pointer`` (at ``field_offset``) that the file cuts short, then stop."""
        have = max(0, self.size - field_offset)
        missing = field_length - have
        self.note(
            codes.UNEXPECTED_EOF, pointer, field_offset, have or None,
            field=pointer, needed=field_length, available=have, missing=missing,
        )
        raise _Stop

    def need(self, length: int, pointer: str) -> int:
        """Check that a fixed-size field fits; return its offset and advance."""
        offset = self.pos
        if self.size - offset < length:
            self.eof(pointer, offset, length)
        self.pos = offset + length
        return offset

    def i32(self, pointer: str) -> tuple[int, int]:
        offset = self.need(4, pointer)
        return int.from_bytes(self.data[offset:offset + 4], "little", signed=True), offset

    def count(self, pointer: str, record_size: int) -> tuple[int, int]:
        """A count field, checked against the bytes that remain (AVA104)."""
        value, offset = self.i32(pointer)
        left = self.remaining()
        if value < 0:
            self.note(codes.COUNT_OUT_OF_RANGE, pointer, offset, 4, value=value)
            raise _Stop
        if value * record_size > left:
            fit = left // record_size
            self.note(
                codes.COUNT_OUT_OF_RANGE,
                pointer,
                offset,
                4,
                value=value,
                needed=value * record_size,
                available=left,
                fit=fit,
                missing=value * record_size - left,
            )
        return value, offset

    # -- sections ----------------------------------------------------------------
    def run(self) -> Model:
        try:
            for section in L.SECTIONS:  # each section is read by the method of its name
                getattr(self, section)()
        except _Stop:
            pass
        return self.model

    def header(self) -> None:
        offset = self.need(1, "/header/magic")
        magic = self.data[offset : offset + 1]
        self.model.magic = magic
        if magic != L.MAGIC:
            self.note(
                codes.BAD_MAGIC,
                "/header/magic",
                offset,
                1,
                value=magic[0],
            )
        offset = self.need(4, "/header/id")
        self.model.header_id = self.data[offset : offset + 4]
        version, offset = self.i32("/header/version")
        self.model.version = version
        if version != L.VERSION:
            self.note(
                codes.UNSUPPORTED_VERSION,
                "/header/version",
                offset,
                4,
                value=version,
            )

    def vertices(self) -> None:
        count, offset = self.count("/vertices", L.VERTEX_SIZE)
        self.layout.vertex_count_offset = offset
        self.layout.vertices_offset = self.pos
        if count * L.VERTEX_SIZE > self.remaining():
            # AVA104 recorded: decoding stops at the count. Reading the records that
            # fit would, when the count is wrong, turn the patch bytes after the
            # true list into made-up vertices and findings about them.
            raise _Stop
        self.model.vertices = np.frombuffer(self.data, "<f4", count * 3, self.pos).reshape(count, 3).astype(np.float32)
        self.pos += count * L.VERTEX_SIZE

    def patches(self) -> None:
        count, offset = self.count("/patches", L.PATCH_SIZE)
        self.layout.patch_count_offset = offset
        if count * L.PATCH_SIZE > self.remaining():
            raise _Stop  # AVA104 recorded: decoding stops at the count, as for the vertices
        self.layout.patch_count = count
        # The count has been checked against the bytes that remain; the records go
        # straight into the model's column arrays (no intermediate copy).
        columns = _PatchColumns(count)
        textures: dict[int, Texture] = {}
        done = 0
        try:
            while done < count:
                done = self._patch_run(columns, done, count)
                if done < count:
                    done = self._textured_patch(columns, done, textures)
        finally:
            self.layout.patch_offsets = columns.offsets[:done]
            self.model.patches = columns.patches(done, textures)

    def _patch_run(self, columns: _PatchColumns, start: int, limit: int) -> int:
        """Copy the longest run of untextured patch records from ``start`` (one frombuffer a probe)."""
        index = start
        probe = 64
        while index < limit:
            fit = min(limit - index, self.remaining() // L.PATCH_SIZE, probe)
            if fit <= 0:
                return index
            view = np.frombuffer(self.data, L.PATCH_DTYPE, fit, self.pos)
            # (width, height) read as one 8-byte word: not 0 exactly when the patch has a texture (R8).
            textured = np.frombuffer(self.data, _SIZE_PAIR, fit, self.pos)["pair"].nonzero()[0]
            run = int(textured[0]) if len(textured) else fit
            columns.store(index, view[:run], self.pos)
            self.pos += run * L.PATCH_SIZE
            index += run
            if run < fit:
                return index
            # Geometric probes keep interleaved textures linear overall; a probe of at most
            # _PROBE_MAX records (about 1 MB) is copied field by field while it is in the cache.
            probe = min(4 * probe, _PROBE_MAX)
        return index

    def _cut_patch(self, index: int) -> None:
        """AVA103 for a patch record that the file cuts short."""
        inside = self.remaining()
        suffix, start, length = _patch_field(inside)
        self.eof(f"/patches/{index}/{suffix}", self.pos + start, length)

    def _textured_patch(self, columns: _PatchColumns, index: int, textures: dict[int, Texture]) -> int:
        """Read patch ``index``, whose (width, height) is not (0, 0), with its chunk (R8)."""
        record_offset = self.pos
        if self.remaining() < L.PATCH_SIZE:
            self._cut_patch(index)
        record = np.frombuffer(self.data, L.PATCH_DTYPE, 1, record_offset)[0]
        width, height = int(record["width"]), int(record["height"])
        size_offset = record_offset + L.PATCH_SIZE
        self.pos = size_offset
        pointer = f"/patches/{index}/texture"
        size, _ = self.i32(f"{pointer}/size")
        left = self.remaining()
        if size < 0 or size > left:
            missing = max(size - left, 0)
            self.note(
                codes.COUNT_OUT_OF_RANGE, f"{pointer}/size", size_offset, 4, value=size, available=left, missing=missing
            )
            raise _Stop
        columns.store(index, np.frombuffer(self.data, L.PATCH_DTYPE, 1, record_offset), record_offset)
        self.layout.texture_size_offsets[index] = size_offset
        chunk = self.data[self.pos : self.pos + size]
        self.pos += size
        texture = Texture(width, height, chunk, max_pixels=self.max_texture_pixels)
        textures[index] = texture
        self._dimension_notes(index, record_offset, texture, size)
        return index + 1

    def _dimension_notes(self, index: int, record_offset: int, texture: Texture, size: int) -> None:
        """AVA305 for malformed dimensions, AVA306 for a texture over max-texture-pixels (R8)."""
        pointer, at = f"/patches/{index}/texture/width", record_offset + L.PATCH_FIELD_OFFSETS["width"]
        width, height, limit = texture.width, texture.height, self.max_texture_pixels
        if not texture.dimensions_valid:
            self.note(codes.TEXTURE_DIMENSIONS, pointer, at, 8, width=width, height=height, size=size, patch=index)
        elif width * height > limit:
            self.note(
                codes.TEXTURE_TOO_LARGE, pointer, at, 8, width=width, height=height, size=size, limit=limit, patch=index
            )

    def reserved(self) -> None:
        offset = self.need(L.RESERVED_SIZE, "/reserved")
        self.layout.reserved_offset = offset
        self.model.reserved = self.data[offset : offset + 4]

    def bones(self) -> None:
        """R13: a pre-order tree, read iteratively; empty when exactly the end id remains.

        Whole, well-formed records are read with a few scalar reads each
        (``_quick_bones``) and built together (``_built_bones``: the transforms
        and vertex lists of all of them gathered in one step each), so 100 000
        small bones cost one pass rather than 100 000 small arrays read one by
        one. A record the quick read cannot take whole (the file ends in it, or
        its count does not fit) is read by ``_bone``, which says what is wrong.

        R13a: a tree that stops (AVA103, AVA104) where the 4 bytes after the reserved
        field are the header id, an id no flag can be (not 0 or 1 as an i32), is a
        file without bones followed by trailing data: what the tree reading noted is
        taken back, and the end id is read right there.
        """
        if self.remaining() <= L.END_ID_SIZE:
            return
        start, noted = self.pos, len(self.anomalies)
        try:
            self._bone_tree()
        except _Stop:
            if not self._boneless_with_tail(start):
                raise
            del self.anomalies[noted:]
            self.model.bones.clear()
            self.layout.bones.clear()
            self.pos = start

    def _boneless_with_tail(self, start: int) -> bool:
        """R13a's test, at a tree that stopped: the header id stands where the first flag would."""
        header_id = self.model.header_id
        stop = self.anomalies[-1].code if self.anomalies else None
        return (
            stop in codes.DECODE_STOPS
            and self.data[start:start + L.END_ID_SIZE] == header_id
            and int.from_bytes(header_id, "little", signed=True) not in (0, 1)
        )

    def _bone_tree(self) -> None:
        records: list[tuple[int, int, int, int | None, int, int]] = []
        pending: list[int | None] = [None]  # parents of the bones still to read
        try:
            while pending:
                self._quick_bones(records, pending)
                if pending:
                    self._flush_bones(records)
                    parent = pending.pop()
                    index = len(self.model.bones)
                    progeny, sibling = self._bone(index, parent)
                    if sibling:
                        pending.append(parent)  # read after this bone's children
                    if progeny:
                        pending.append(index)  # the first child comes next
        finally:
            self._flush_bones(records)

    def _flush_bones(self, records: list) -> None:
        if records:
            bones, layouts = _built_bones(self.data, records)
            records.clear()
            self.model.bones.extend(bones)
            self.layout.bones.extend(layouts)

    def _quick_bones(self, records: list, pending: list) -> None:
        """Read records into ``records`` while they are whole and their counts fit; stop before one that is not."""
        data, size, pos = self.data, self.size, self.pos
        find, count_at, flags_at = data.find, _COUNT.unpack_from, _FLAGS.unpack_from
        index = len(self.model.bones) + len(records)
        try:
            while pending:
                name_end = find(b"\0", pos + L.BONE_FLAGS_SIZE) if pos + L.BONE_FLAGS_SIZE <= size else -1
                count_offset = name_end + 1 + _COUNT_AT
                if name_end < 0 or count_offset + 4 > size:
                    return
                (count,) = count_at(data, count_offset)
                end = count_offset + 4 + 4 * count
                if count < 0 or end > size:
                    return
                progeny, sibling = flags_at(data, pos)
                parent = pending.pop()
                records.append((pos, name_end, count, parent, progeny, sibling))
                if progeny not in (0, 1) or sibling not in (0, 1):
                    self._flag_notes(index, pos, progeny, sibling)
                pos = end
                if sibling:
                    pending.append(parent)  # read after this bone's children
                if progeny:
                    pending.append(index)  # the first child comes next
                index += 1
        finally:
            self.pos = pos

    def _flag_notes(self, index: int, start: int, progeny: int, sibling: int) -> None:
        for (flag_name, field_offset, length), value in zip(_BONE_FIELDS, (progeny, sibling), strict=True):
            if value not in (0, 1):
                self.note(
                    codes.BONE_FLAG_VALUE,
                    f"/bones/{index}/{flag_name}",
                    start + field_offset,
                    length,
                    flag=flag_name,
                    value=value,
                    bone=index,
                )

    def _bone(self, index: int, parent: int | None) -> tuple[int, int]:
        start = self.pos
        pointer = f"/bones/{index}"
        if self.remaining() < L.BONE_FLAGS_SIZE:
            inside = self.remaining()
            flag, field_offset, length = next(f for f in _BONE_FIELDS if f[1] + f[2] > inside)
            self.eof(f"{pointer}/{flag}", start + field_offset, length)
        flags = np.frombuffer(self.data, L.BONE_FLAGS_DTYPE, 1, start)[0]
        progeny, sibling = int(flags["progeny"]), int(flags["sibling"])
        self.pos = start + L.BONE_FLAGS_SIZE
        name_end = self.data.find(b"\0", self.pos)
        if name_end < 0:
            self.eof(f"{pointer}/name", self.pos, self.remaining() + 1)
        name = self.data[self.pos : name_end]
        self.pos = name_end + 1
        transform_offset = self.pos
        if self.remaining() < L.BONE_TRANSFORM_SIZE:
            inside = self.remaining()
            name_, field_offset, length = next(f for f in _TRANSFORM_FIELDS if f[1] + f[2] > inside)
            self.eof(f"{pointer}/{name_}", transform_offset + field_offset, length)
        transform = np.frombuffer(self.data, L.BONE_TRANSFORM_DTYPE, 1, transform_offset)[0]
        self.pos = transform_offset + L.BONE_TRANSFORM_SIZE
        count = int(transform["count"])
        count_offset = transform_offset + _COUNT_AT
        left = self.remaining()
        # Copies: a view would keep the whole file's bytes alive as long as the model.
        bone = Bone(
            name=name,
            parent=parent,
            translate=transform["translate"].copy(),
            rotate=transform["rotate"].copy(),
            roll=transform["roll"].copy(),
            stored_flags=(progeny, sibling),
        )
        self.model.bones.append(bone)
        layout = BoneLayout(start, len(name) + 1, 0)
        self.layout.bones.append(layout)
        if count < 0 or 4 * count > left:
            missing = max(4 * count - left, 0)
            self.note(
                codes.COUNT_OUT_OF_RANGE, f"{pointer}/vertices", count_offset, 4,
                value=count, available=left, missing=missing,
            )
            raise _Stop
        bone.vertices = np.frombuffer(self.data, "<i4", count, self.pos).astype(np.int32)
        layout.vertex_count = count
        self.pos += 4 * count
        self._flag_notes(index, start, progeny, sibling)
        return progeny, sibling

    def end_id(self) -> None:
        offset = self.need(L.END_ID_SIZE, "/end_id")
        self.layout.end_id_offset = offset
        end_id = self.data[offset : offset + 4]
        self.model.end_id = end_id
        if end_id != self.model.header_id:
            self.note(
                codes.END_ID_MISMATCH,
                "/end_id",
                offset,
                4,
                end_id=end_id.hex(),
                header_id=self.model.header_id.hex(),
            )

    def trailing(self) -> None:
        if self.pos < self.size:
            self.layout.trailing_offset = self.pos
            self.model.trailing = self.data[self.pos :]
            self.note(
                codes.TRAILING_DATA,
                "/trailing",
                self.pos,
                self.size - self.pos,
                count=self.size - self.pos,
            )
            self.pos = self.size


def loads(data: bytes | bytearray | memoryview, *, max_texture_pixels: int = DEFAULT_MAX_TEXTURE_PIXELS) -> Model:
    """Decode AVA v1 bytes into a ``Model``; anomalies are recorded, never raised."""
    if isinstance(data, (bytearray, memoryview)):
        data = bytes(data)
    elif not isinstance(data, bytes):
        raise TypeError(f"loads() takes bytes, not {type(data).__name__}")
    return _Decoder(data, max_texture_pixels).run()

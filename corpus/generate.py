"""Writes the avalint corpus: small AVA v1 files, valid and one per defect, with their expected findings.

    python corpus/generate.py            # (re)write every file of the corpus
    python corpus/generate.py --check    # write nothing; exit 1 if the committed corpus differs
    python corpus/generate.py --out DIR  # write a fresh corpus into DIR

Every file is built from ``avalint.format.samples`` models written with ``avalint.dumps``;
defects the model cannot express (bad counts, cut files) are byte edits at offsets
computed from the layout of SPEC §1, independently of the decoder. The generator
is deterministic: the same avalint gives the same bytes.

Beside every ``NAME.ava`` it writes ``NAME.expected.json``: the findings of the
default rule selection, from ``avalint.analysis.engine.check_file``, as a sorted list of
``{code, pointer, offset}``. Valid files have none. ``corpus/interop/`` holds
verbatim copies of the specification's examples; only their expectations are
written here. ``corpus/README.md`` is written from the descriptions below, so
every file is described.
"""

from __future__ import annotations

import argparse
import json
import shutil
import struct
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

import avalint
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.codec import rle
from avalint.format.model import Bone, Model, Texture

HERE = Path(__file__).resolve().parent
FOLDERS = ("valid", "invalid", "damaged")


@dataclass(frozen=True)
class Case:
    folder: str
    name: str
    description: str
    build: Callable[[], bytes]
    # The configuration the file is checked with, written beside it as NAME.config.toml
    # (the budgets of SPEC §2 group 6 report nothing unless a limit is set).
    config: str | None = None


CASES: list[Case] = []


def case(folder: str, name: str, description: str, config: str | None = None):
    def register(build: Callable[[], bytes]) -> Callable[[], bytes]:
        CASES.append(Case(folder, name, description, build, config))
        return build

    return register


# -- byte positions (SPEC §1), computed from the model, not by decoding -------------


def patch_offsets(model: Model) -> list[int]:
    """Offset of every patch record: after the header, the vertices and the count."""
    offset = L.HEADER_SIZE + L.COUNT_SIZE + L.VERTEX_SIZE * len(model.vertices) + L.COUNT_SIZE
    offsets = []
    for index in range(len(model.patches)):
        offsets.append(offset)
        offset += L.PATCH_SIZE
        texture = model.patches.textures.get(index)
        if texture is not None:
            offset += L.TEXTURE_SIZE_FIELD + len(texture.chunk)  # R8
    offsets.append(offset)  # the reserved field
    return offsets


def patch_count_offset(model: Model) -> int:
    return L.HEADER_SIZE + L.COUNT_SIZE + L.VERTEX_SIZE * len(model.vertices)


def bone_offsets(model: Model) -> list[int]:
    """Offset of every bone record; the last entry is the end id's offset."""
    offset = patch_offsets(model)[-1] + L.RESERVED_SIZE
    offsets = []
    for bone in model.bones:
        offsets.append(offset)
        offset += L.BONE_FLAGS_SIZE + len(bone.name) + 1 + L.BONE_TRANSFORM_SIZE + 4 * len(bone.vertices)
    offsets.append(offset)
    return offsets


def bone_count_offset(model: Model, index: int) -> int:
    bone = model.bones[index]
    return bone_offsets(model)[index] + L.BONE_FLAGS_SIZE + len(bone.name) + 1 + 36


def put_i32(data: bytes, offset: int, value: int) -> bytes:
    out = bytearray(data)
    struct.pack_into("<i", out, offset, value)
    return bytes(out)


# -- models ---------------------------------------------------------------------------


def skeleton() -> Model:
    """The cube with a small tree: root, two children (the first with a child), every vertex once."""
    model = samples.cube()
    model.bones = [
        Bone(b"root", None, (0.5, 0.5, 0.5), (0, 0, 0), (0, 1, 0), [0, 1]),
        Bone(b"arm", 0, (1, 0, 0), (0, 0, 90), (0, 1, 0), [2, 3]),
        Bone(b"hand", 1, (0.5, 0, 0), (0, 0, 0), (0, 1, 0), [4, 5]),
        Bone(b"leg", 0, (0, -1, 0), (0, 0, 0), (0, 0, 1), [6, 7]),
    ]
    return model


def with_bone(model: Model, index: int, **changes) -> Model:
    bones = list(model.bones)
    bones[index] = replace(bones[index], **changes)
    return replace(model, bones=bones)


def two_patches() -> Model:
    """grid(2, 1): two patches sharing the edge between vertices 1 and 4."""
    return samples.grid(2, 1)


def with_patch_arrays(model: Model, *, corners=None, controls=None, attributes=None) -> Model:
    patches = model.patches.copy()
    if corners is not None:
        patches.corners = np.array(corners, np.int32)
    if controls is not None:
        patches.controls = np.array(controls, np.float32)
    if attributes is not None:
        patches.attributes = np.array(attributes, np.float32)
    return replace(model, patches=patches)


def set_attribute(model: Model, patch: int, name: str, value: float) -> Model:
    attributes = model.patches.attributes.copy()
    attributes[patch, L.ATTRIBUTE_INDEX[name]] = value
    return with_patch_arrays(model, attributes=attributes)


# A 6 x 2 texture whose channel rows show literals, runs and a run across two
# channel rows of the same pixel row (green and blue are both 200 in row 0).
TEXTURE_W, TEXTURE_H = 6, 2


def small_texture() -> np.ndarray:
    pixels = np.empty((TEXTURE_H, TEXTURE_W, 4), np.uint8)
    pixels[0, :, 0] = [0, 40, 80, 120, 160, 200]
    pixels[0, :, 1] = 200
    pixels[0, :, 2] = 200
    pixels[0, :, 3] = 255
    pixels[1, :, 0] = 10
    pixels[1, :, 1] = [20, 20, 20, 30, 30, 30]
    pixels[1, :, 2] = 30
    pixels[1, :, 3] = [1, 2, 3, 4, 5, 6]
    return pixels


def channel_rows() -> list[bytes]:
    planes = rle.pixels_to_planes(small_texture())
    return [bytes(row) for row in planes]


def canonical_rows() -> list[bytes]:
    """The canonical (R14) packing of each channel row of ``small_texture``."""
    return [rle.encode_row(row) for row in channel_rows()]


def textured_cube_with_chunk(chunk: bytes, width: int = TEXTURE_W, height: int = TEXTURE_H) -> Model:
    """The cube whose patch 0 carries this RLE chunk exactly as given."""
    model = samples.cube()
    patches = model.patches.copy()
    patches.textures[0] = Texture(width, height, chunk)
    return replace(model, patches=patches)


def literal_bytes(values: bytes) -> bytes:
    """One literal packet (R11: control n copies n + 1 bytes)."""
    assert 1 <= len(values) <= 128
    return bytes([len(values) - 1]) + values


def run_bytes(value: int, count: int) -> bytes:
    """One run packet repeating ``value`` ``count`` times (2..128)."""
    assert 2 <= count <= 128
    return bytes([257 - count, value])


# -- valid files ------------------------------------------------------------------------


@case("valid", "empty", "No vertices, no patches, no bones: the smallest valid file (25 bytes).")
def _empty() -> bytes:
    return avalint.dumps(Model())


@case("valid", "one_patch", "One flat patch over four vertices (an open sheet: its boundary edges are AVA214, "
      "which is off by default).")
def _one_patch() -> bytes:
    return avalint.dumps(samples.grid(1, 1))


@case("valid", "cube", "A closed, consistently oriented unit cube of six bilinear patches.")
def _cube() -> bytes:
    return avalint.dumps(samples.cube())


@case("valid", "textured_cube", "The cube with canonical textures on three patches: a 16 x 8 gradient, 8 x 4 noise "
      "and a 24 x 6 mix of flat color, gradient and noise.")
def _textured_cube() -> bytes:
    model = samples.with_textures(
        samples.cube(), {0: samples.gradient(16, 8), 2: samples.noise(8, 4, seed=1), 5: samples.mixed(24, 6, seed=2)}
    )
    return avalint.dumps(model)


@case("valid", "skeleton", "The cube with a four-bone tree (a root with two children, the first with a child of "
      "its own), every vertex assigned to exactly one bone.")
def _skeleton() -> bytes:
    return avalint.dumps(skeleton())


DEEP_CHAIN_BONES = 2000


@case("valid", "deep_bone_chain", f"The cube with a chain of {DEEP_CHAIN_BONES} bones, each the only child of the one "
      "before: deeper than any recursion limit, read iteratively (R13).")
def _deep_bone_chain() -> bytes:
    model = samples.cube()
    model.bones = samples.bones_covering(len(model.vertices), DEEP_CHAIN_BONES, chain=True)
    return avalint.dumps(model)


@case("valid", "wide_textures", "Three patches with textures wider than a PackBits packet (128 bytes): a 300 x 4 mix, "
      "a 129 x 3 gradient and a 257 x 1 flat row (runs of 128, 128 and a literal of 1).")
def _wide_textures() -> bytes:
    flat = np.full((1, 257, 4), (90, 160, 220, 255), np.uint8)
    model = samples.with_textures(
        samples.grid(3, 1), {0: samples.mixed(300, 4, seed=3), 1: samples.gradient(129, 3), 2: flat}
    )
    return avalint.dumps(model)


@case("valid", "texture_equal_length_packing", "A 3 x 1 texture packed as literal + run instead of the canonical "
      "single literal: not the canonical bytes, but no longer, so not AVA307; it must write back unchanged.")
def _texture_equal_length_packing() -> bytes:
    # Channel rows (1, 2, 2): canonical is one 3-byte literal (4 bytes); a 1-byte
    # literal and a 2-byte run is also 4 bytes (R14's tie-break picks the former).
    rows = [literal_bytes(b"\x01") + run_bytes(2, 2)] * 4
    canonical = rle.encode_row(b"\x01\x02\x02")
    assert canonical != rows[0] and len(canonical) == len(rows[0])
    return avalint.dumps(textured_cube_with_chunk(b"".join(rows), 3, 1))


# -- invalid files: file structure (AVA101–AVA106) ---------------------------------------


@case("invalid", "AVA101_bad_magic", "The cube with a first byte of 'b' (0x62) instead of 'B'; the rest is intact.")
def _bad_magic() -> bytes:
    return avalint.dumps(replace(samples.cube(), magic=b"b"))


@case("invalid", "AVA102_version_2", "The cube declaring version 2; the v1 layout follows.")
def _version_2() -> bytes:
    return avalint.dumps(replace(samples.cube(), version=2))


@case("invalid", "AVA103_cut_in_header_id", "The first 3 bytes of the cube: the file ends inside the header id.")
def _cut_in_header_id() -> bytes:
    return avalint.dumps(samples.cube())[:3]


@case("invalid", "AVA103_cut_in_patch_after_texture", "The textured cube cut inside control point p7 of patch 5: "
      "the patch count fitted when read, but the texture chunks of earlier patches took the room.")
def _cut_in_patch_after_texture() -> bytes:
    model = samples.with_textures(samples.cube(), {0: samples.noise(16, 4, seed=4)})
    data = avalint.dumps(model)
    p7 = patch_offsets(model)[5] + L.PATCH_FIELD_OFFSETS["controls"] + 12 * L.CONTROL_INDEX["p7"]
    return data[: p7 + 5]


@case("invalid", "AVA103_cut_in_bone_name", "The skeleton cut inside the name of bone 2 ('ha' of 'hand'): no NUL "
      "terminator follows.")
def _cut_in_bone_name() -> bytes:
    model = skeleton()
    name = bone_offsets(model)[2] + L.BONE_FLAGS_SIZE
    return avalint.dumps(model)[: name + 2]


@case("invalid", "AVA103_cut_in_bone_translate", "The skeleton cut 6 bytes into the translate of bone 3 (inside y).")
def _cut_in_bone_translate() -> bytes:
    model = skeleton()
    bone = model.bones[3]
    translate = bone_offsets(model)[3] + L.BONE_FLAGS_SIZE + len(bone.name) + 1
    return avalint.dumps(model)[: translate + 6]


@case("invalid", "AVA103_cut_in_end_id", "The cube without the last 2 bytes: the end id is cut in half.")
def _cut_in_end_id() -> bytes:
    return avalint.dumps(samples.cube())[:-2]


@case("invalid", "AVA104_negative_vertex_count", "The cube with a vertex count of -1.")
def _negative_vertex_count() -> bytes:
    return put_i32(avalint.dumps(samples.cube()), L.HEADER_SIZE, -1)


@case("invalid", "AVA104_vertex_count_too_large", "The cube with a vertex count of 0x7fffffff: it needs 24 GiB, "
      "the file has 1.5 kB; nothing may be allocated from it.")
def _vertex_count_too_large() -> bytes:
    return put_i32(avalint.dumps(samples.cube()), L.HEADER_SIZE, 0x7FFFFFFF)


@case("invalid", "AVA104_cut_in_vertices", "The cube cut inside vertex 5: the vertex count needs more bytes than "
      "remain.")
def _cut_in_vertices() -> bytes:
    return avalint.dumps(samples.cube())[: L.HEADER_SIZE + L.COUNT_SIZE + 5 * L.VERTEX_SIZE + 7]


@case("invalid", "AVA104_patch_count_too_large", "The cube declaring 7 patches where 6 follow.")
def _patch_count_too_large() -> bytes:
    model = samples.cube()
    return put_i32(avalint.dumps(model), patch_count_offset(model), 7)


@case("invalid", "AVA104_texture_size_too_large", "A textured cube whose texture size field declares 1000 bytes "
      "more than the file holds.")
def _texture_size_too_large() -> bytes:
    model = textured_cube_with_chunk(b"".join(canonical_rows()))
    data = avalint.dumps(model)
    size = patch_offsets(model)[0] + L.PATCH_SIZE
    return put_i32(data, size, len(data) - (size + 4) + 1000)


@case("invalid", "AVA104_negative_texture_size", "A textured cube whose texture size field is -1.")
def _negative_texture_size() -> bytes:
    model = textured_cube_with_chunk(b"".join(canonical_rows()))
    return put_i32(avalint.dumps(model), patch_offsets(model)[0] + L.PATCH_SIZE, -1)


@case("invalid", "AVA104_bone_vertex_count_too_large", "The skeleton whose last bone declares 1000 vertex indices "
      "where 2 follow.")
def _bone_vertex_count_too_large() -> bytes:
    model = skeleton()
    return put_i32(avalint.dumps(model), bone_count_offset(model, 3), 1000)


@case("invalid", "AVA105_end_id_mismatch", "The cube (header id 'AVA1') closed by the end id 00000000.")
def _end_id_mismatch() -> bytes:
    return avalint.dumps(replace(samples.cube(), end_id=b"\0\0\0\0"))


@case("invalid", "AVA106_trailing_data", "The skeleton followed by 8 bytes after its end id.")
def _trailing_data() -> bytes:
    return avalint.dumps(replace(skeleton(), trailing=b"\0garbage"))


@case("invalid", "AVA106_boneless_with_tail", "The cube (no bones) followed by 8 bytes after its end id: read as "
      "a bone tree it would stop, and the 4 bytes after the reserved field are the header id, so the file has no "
      "bones and the rest is trailing data (R13a).")
def _boneless_with_tail() -> bytes:
    return avalint.dumps(samples.cube()) + b"\0garbage"


@case("invalid", "AVA106_second_file_appended", "The cube followed by a second copy of itself (R13a: a boneless "
      "file with a file appended).")
def _second_file_appended() -> bytes:
    return avalint.dumps(samples.cube()) * 2


@case("invalid", "AVA103_cut_tree_header_id_1", "The skeleton with header id 01 00 00 00, cut inside the translate "
      "of its last bone: an id a progeny flag can be, so R13a does not apply and the tree reads as cut.")
def _cut_tree_header_id_1() -> bytes:
    model = replace(skeleton(), header_id=b"\1\0\0\0")
    translate = bone_offsets(model)[3] + L.BONE_FLAGS_SIZE + len(b"leg\0")
    return avalint.dumps(model)[: translate + 5]


# -- invalid files: geometry (AVA201–AVA214) ----------------------------------------------


@case("invalid", "AVA201_corner_index_too_large", "The cube whose patch 5 has corner 3 = 8; the file has 8 vertices.")
def _corner_too_large() -> bytes:
    model = samples.cube()
    corners = model.patches.corners.copy()
    corners[5, 3] = 8
    return avalint.dumps(with_patch_arrays(model, corners=corners))


@case("invalid", "AVA201_corner_index_negative", "The cube whose patch 5 has corner 3 = -1.")
def _corner_negative() -> bytes:
    model = samples.cube()
    corners = model.patches.corners.copy()
    corners[5, 3] = -1
    return avalint.dumps(with_patch_arrays(model, corners=corners))


@case("invalid", "AVA202_nan_vertex", "The cube with vertex 6 at (NaN, 1, 1); its patches' control points are "
      "those of the intact cube.")
def _nan_vertex() -> bytes:
    model = samples.cube()
    vertices = model.vertices.copy()
    vertices[6, 0] = np.nan
    return avalint.dumps(replace(model, vertices=vertices))


@case("invalid", "AVA202_inf_control", "The cube with control point p6 (an interior point) of patch 1 at +Inf in x.")
def _inf_control() -> bytes:
    model = samples.cube()
    controls = model.patches.controls.copy()
    controls[1, L.CONTROL_INDEX["p6"], 0] = np.inf
    return avalint.dumps(with_patch_arrays(model, controls=controls))


@case("invalid", "AVA203_degenerate_patch", "One patch over three vertices with corners (0, 1, 2, 2): a triangle "
      "posing as a quad.")
def _degenerate_patch() -> bytes:
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    return avalint.dumps(Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 2, 2]])))


@case("invalid", "AVA204_duplicate_patch", "A two-sided sheet: the same four corners walked both ways, so every edge "
      "is shared by exactly two patches in opposite directions; only the duplicate is wrong.")
def _duplicate_patch() -> bytes:
    model = samples.grid(1, 1)
    corners = np.array([[0, 1, 3, 2], [0, 2, 3, 1]], np.int32)
    return avalint.dumps(replace(model, patches=samples.patches_for(model.vertices, corners)))


@case("invalid", "AVA205_unused_vertex", "The cube plus a ninth vertex at (2, 2, 2) that no patch uses.")
def _unused_vertex() -> bytes:
    model = samples.cube()
    vertices = np.vstack([model.vertices, [[2, 2, 2]]]).astype(np.float32)
    return avalint.dumps(replace(model, vertices=vertices))


@case("invalid", "AVA206_coincident_vertices", "Two patches side by side that do not share vertices: vertices 4 and "
      "7 of the second sit exactly on vertices 1 and 2 of the first.")
def _coincident_vertices() -> bytes:
    vertices = np.array(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0]], np.float32
    )
    corners = [[0, 1, 2, 3], [4, 5, 6, 7]]
    return avalint.dumps(Model(vertices=vertices, patches=samples.patches_for(vertices, corners)))


@case("invalid", "AVA211_edge_crack", "grid(2, 1) with control point p9 of patch 1, on the edge it shares with patch "
      "0, moved 0.01 along x.")
def _edge_crack() -> bytes:
    model = two_patches()
    controls = model.patches.controls.copy()
    controls[1, L.CONTROL_INDEX["p9"], 0] += 0.01
    return avalint.dumps(with_patch_arrays(model, controls=controls))


@case("invalid", "AVA212_non_manifold_edge", "grid(2, 1) plus a third patch standing up on the edge (1, 4): three "
      "patches share that edge.")
def _non_manifold_edge() -> bytes:
    model = two_patches()
    vertices = np.vstack([model.vertices, [[1, 0, 1], [1, 1, 1]]]).astype(np.float32)
    corners = np.vstack([model.patches.corners, [[4, 1, 6, 7]]])
    return avalint.dumps(replace(model, vertices=vertices, patches=samples.patches_for(vertices, corners)))


@case("invalid", "AVA213_inconsistent_orientation", "grid(2, 1) with patch 1 walked the other way round (corners "
      "1, 4, 5, 2): both patches walk their shared edge from vertex 1 to vertex 4.")
def _inconsistent_orientation() -> bytes:
    model = two_patches()
    corners = np.array([[0, 1, 4, 3], [1, 4, 5, 2]], np.int32)
    return avalint.dumps(replace(model, patches=samples.patches_for(model.vertices, corners)))


@case("invalid", "AVA214_boundary_edge_open_sheet", "A 2 x 2 sheet: its eight outer edges are used by one patch each. "
      "AVA214 is off by default, so the default findings are none; `--extend-select AVA214` reports them.")
def _boundary_edge() -> bytes:
    return avalint.dumps(samples.grid(2, 2))


# -- invalid files: textures (AVA301–AVA307) ------------------------------------------------


@case("invalid", "AVA301_overrun_stream_packed", "A textured cube whose 6 x 2 texture was packed as one continuous "
      "stream: a run of thirteen 200s (the last red byte of pixel row 0, then all its green and blue) crosses two "
      "row ends, and the rows read after it come up short. Read as one stream the data fills the texture exactly, "
      "so the fix is safe.")
def _overrun_stream_packed() -> bytes:
    stream = rle.encode_row(b"".join(channel_rows()))
    chunk = textured_cube_with_chunk(stream)
    scan = rle.scan(stream, TEXTURE_W, TEXTURE_H)
    assert len(scan.overruns) and scan.stream_exact
    return avalint.dumps(chunk)


@case("invalid", "AVA301_overrun_not_repairable", "A textured cube whose red row of pixel row 1 is one run of 8 in "
      "a 6-pixel row; the other rows are canonical. Read as one stream the data yields 2 bytes too many: no fix.")
def _overrun_not_repairable() -> bytes:
    rows = canonical_rows()
    rows[4] = run_bytes(10, 8)
    chunk = b"".join(rows)
    scan = rle.scan(chunk, TEXTURE_W, TEXTURE_H)
    assert len(scan.overruns) == 1 and not scan.stream_exact
    return avalint.dumps(textured_cube_with_chunk(chunk))


@case("invalid", "AVA302_noop", "A textured cube whose canonical texture has one -128 no-op byte (0x80) at the start "
      "of the green row of pixel row 0.")
def _noop() -> bytes:
    rows = canonical_rows()
    rows[1] = b"\x80" + rows[1]
    return avalint.dumps(textured_cube_with_chunk(b"".join(rows)))


@case("invalid", "AVA303_truncated_in_literal", "A textured cube whose texture data ends 3 bytes into the 6-byte "
      "literal of the alpha row of pixel row 1 (the size field says so: the chunk is short, not the file).")
def _truncated_in_literal() -> bytes:
    rows = canonical_rows()
    assert rows[7] == literal_bytes(bytes([1, 2, 3, 4, 5, 6]))
    return avalint.dumps(textured_cube_with_chunk(b"".join(rows)[:-3]))


@case("invalid", "AVA303_truncated_rows_missing", "A textured cube whose texture data holds only the four channel "
      "rows of pixel row 0: the chunk ends between packets.")
def _truncated_rows_missing() -> bytes:
    return avalint.dumps(textured_cube_with_chunk(b"".join(canonical_rows()[:4])))


@case("invalid", "AVA304_slack", "A textured cube whose canonical texture data is followed by 2 bytes inside the "
      "chunk (a stray run packet).")
def _slack() -> bytes:
    return avalint.dumps(textured_cube_with_chunk(b"".join(canonical_rows()) + run_bytes(0, 6)))


@case("invalid", "AVA305_negative_width", "A textured cube whose texture is -6 x 2; its chunk is skipped by its size.")
def _negative_width() -> bytes:
    return avalint.dumps(textured_cube_with_chunk(b"".join(canonical_rows()), -TEXTURE_W, TEXTURE_H))


@case("invalid", "AVA305_zero_height", "A textured cube whose texture is 6 x 0 (only one dimension zero).")
def _zero_height() -> bytes:
    return avalint.dumps(textured_cube_with_chunk(b"".join(canonical_rows()), TEXTURE_W, 0))


@case("invalid", "AVA306_texture_too_large", "A textured cube whose texture claims 4097 x 4097 pixels (over the "
      "default max-texture-pixels of 16777216) with a 16-byte chunk; nothing is decoded.")
def _texture_too_large() -> bytes:
    return avalint.dumps(textured_cube_with_chunk(run_bytes(7, 128) * 8, 4097, 4097))


@case("invalid", "AVA307_not_canonical_literals", "A textured cube whose texture is packed one literal per byte: "
      "valid, but 96 bytes where the canonical packing takes far fewer.")
def _not_canonical_literals() -> bytes:
    rows = [b"".join(literal_bytes(bytes([value])) for value in row) for row in channel_rows()]
    return avalint.dumps(textured_cube_with_chunk(b"".join(rows)))


@case("invalid", "AVA307_not_canonical_split_run", "A textured cube whose canonical texture has the run of six 10s "
      "(red, pixel row 1) split into two runs of three.")
def _not_canonical_split_run() -> bytes:
    rows = canonical_rows()
    assert rows[4] == run_bytes(10, 6)
    rows[4] = run_bytes(10, 3) * 2
    return avalint.dumps(textured_cube_with_chunk(b"".join(rows)))


# -- invalid files: materials (AVA401–AVA403) -------------------------------------------------


@case("invalid", "AVA401_nan_attribute", "The cube with a roughness of NaN on patch 2.")
def _nan_attribute() -> bytes:
    return avalint.dumps(set_attribute(samples.cube(), 2, "roughness", np.nan))


@case("invalid", "AVA401_inf_spec_size", "The cube with a specular size of +Inf on patch 4.")
def _inf_attribute() -> bytes:
    return avalint.dumps(set_attribute(samples.cube(), 4, "spec_size", np.inf))


@case("invalid", "AVA402_color_out_of_range", "The cube with color red 1.5 on patch 0 (color-range is [0, 1]).")
def _color_out_of_range() -> bytes:
    return avalint.dumps(set_attribute(samples.cube(), 0, "color_r", 1.5))


@case("invalid", "AVA402_specular_negative", "The cube with specular green -0.25 on patch 3.")
def _specular_negative() -> bytes:
    return avalint.dumps(set_attribute(samples.cube(), 3, "spec_g", -0.25))


@case("invalid", "AVA403_negative_roughness", "The cube with a roughness of -0.5 on patch 1.")
def _negative_roughness() -> bytes:
    return avalint.dumps(set_attribute(samples.cube(), 1, "roughness", -0.5))


# -- invalid files: bones (AVA501–AVA509) ------------------------------------------------------


@case("invalid", "AVA501_progeny_flag_2", "The skeleton whose root stores a progeny flag of 2 (it has children, so "
      "the flag reads as 1).")
def _progeny_flag_2() -> bytes:
    model = skeleton()
    return avalint.dumps(with_bone(model, 0, stored_flags=(2, 0)))


@case("invalid", "AVA501_sibling_flag_minus_1", "The skeleton whose bone 1 ('arm') stores a sibling flag of -1 (it "
      "has a next sibling, 'leg').")
def _sibling_flag_minus_1() -> bytes:
    model = skeleton()
    return avalint.dumps(with_bone(model, 1, stored_flags=(1, -1)))


@case("invalid", "AVA502_bone_vertex_out_of_range", "The skeleton whose bone 3 lists vertex 8 besides 6 and 7; the "
      "file has 8 vertices.")
def _bone_vertex_too_large() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 3, vertices=[6, 7, 8]))


@case("invalid", "AVA502_bone_vertex_negative", "The skeleton whose bone 0 lists vertex -1 besides 0 and 1.")
def _bone_vertex_negative() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 0, vertices=[0, 1, -1]))


@case("invalid", "AVA503_bone_vertex_duplicate", "The skeleton whose bone 2 lists vertex 4 twice (4, 5, 4).")
def _bone_vertex_duplicate() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 2, vertices=[4, 5, 4]))


@case("invalid", "AVA504_vertex_multiple_bones", "The skeleton whose bone 3 also lists vertex 0, already claimed by "
      "the root.")
def _vertex_multiple_bones() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 3, vertices=[6, 7, 0]))


@case("invalid", "AVA505_vertex_unassigned", "The skeleton whose bone 3 lists only vertex 6: vertex 7, used by three "
      "patches, belongs to no bone.")
def _vertex_unassigned() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 3, vertices=[6]))


@case("invalid", "AVA505_rig_without_skinning", "The skeleton whose four bones list no vertex at all: one finding "
      "at /bones, not one per vertex.")
def _rig_without_skinning() -> bytes:
    model = skeleton()
    return avalint.dumps(replace(model, bones=[replace(bone, vertices=np.zeros(0, np.int32)) for bone in model.bones]))


@case("invalid", "AVA506_bone_name_empty", "The skeleton whose bone 2 has an empty name (a lone NUL).")
def _bone_name_empty() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 2, name=b""))


@case("invalid", "AVA507_bone_name_duplicate", "The skeleton whose bones 1 and 3 are both named 'arm'.")
def _bone_name_duplicate() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 3, name=b"arm"))


@case("invalid", "AVA508_bone_name_utf8", "The skeleton whose bone 2 is named 'hand\\u00e9' in UTF-8 (bytes 68 61 "
      "6e 64 c3 a9): not printable ASCII.")
def _bone_name_utf8() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 2, name="hand\u00e9".encode()))


@case("invalid", "AVA508_bone_name_control_byte", "The skeleton whose bone 1 is named 'ar\\tm' (a tab, 0x09).")
def _bone_name_control() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 1, name=b"ar\tm"))


@case("invalid", "AVA509_nan_bone_translate", "The skeleton whose bone 1 has a translate of (1, NaN, 0).")
def _nan_bone_translate() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 1, translate=(1, np.nan, 0)))


@case("invalid", "AVA509_inf_bone_roll", "The skeleton whose bone 3 has a roll handle of (0, 0, -Inf).")
def _inf_bone_roll() -> bytes:
    return avalint.dumps(with_bone(skeleton(), 3, roll=(0, 0, -np.inf)))


# -- invalid files: budgets (AVA601–AVA606), each with the configuration that sets its limit ----------


def textured_cube() -> Model:
    return samples.with_textures(
        samples.cube(), {0: samples.gradient(16, 8), 2: samples.noise(8, 4, seed=1), 5: samples.mixed(24, 6, seed=2)}
    )


@case("invalid", "AVA601_vertices_over_budget", "The cube (8 vertices) checked with max-vertices = 6.",
      config="max-vertices = 6\n")
def _vertices_over_budget() -> bytes:
    return avalint.dumps(samples.cube())


@case("invalid", "AVA602_patches_over_budget", "The cube (6 patches) checked with max-patches = 4.",
      config="max-patches = 4\n")
def _patches_over_budget() -> bytes:
    return avalint.dumps(samples.cube())


@case("invalid", "AVA602_cut_file_over_budget", "The textured cube cut inside the texture of patch 5, checked with "
      "max-patches = 4: the declared count (6) decoded, so it is judged though the file is cut (AVA104: the "
      "texture size needs more bytes than remain).",
      config="max-patches = 4\n")
def _cut_file_over_budget() -> bytes:
    model = textured_cube()
    return avalint.dumps(model)[: patch_offsets(model)[5] + L.PATCH_SIZE + L.TEXTURE_SIZE_FIELD + 3]


@case("invalid", "AVA603_texture_side_over_budget", "The textured cube (16 x 8, 8 x 4 and 24 x 6 textures) checked "
      "with max-texture-side = 16: the 24 x 6 texture of patch 5 is too wide.", config="max-texture-side = 16\n")
def _texture_side_over_budget() -> bytes:
    return avalint.dumps(textured_cube())


@case("invalid", "AVA603_total_texture_pixels_over_budget", "The textured cube, whose textures hold 128 + 32 + 144 = "
      "304 pixels, checked with max-total-texture-pixels = 300.", config="max-total-texture-pixels = 300\n")
def _total_texture_pixels_over_budget() -> bytes:
    return avalint.dumps(textured_cube())


@case("invalid", "AVA604_texture_not_power_of_two", "The textured cube with AVA604 selected (it is off by default): "
      "the 24 x 6 texture of patch 5 has neither side a power of two.", config='extend-select = ["AVA604"]\n')
def _texture_not_power_of_two() -> bytes:
    return avalint.dumps(textured_cube())


@case("invalid", "AVA605_too_many_bones", "The skeleton (4 bones) checked with max-bones = 3.",
      config="max-bones = 3\n")
def _too_many_bones() -> bytes:
    return avalint.dumps(skeleton())


@case("invalid", "AVA605_bone_tree_too_deep", "The skeleton (root, arm, hand: 3 levels) checked with "
      "max-bone-depth = 2: bone 2 ('hand') is the first at depth 3.", config="max-bone-depth = 2\n")
def _bone_tree_too_deep() -> bytes:
    return avalint.dumps(skeleton())


@case("invalid", "AVA606_file_over_size_budget", "The cube (1513 bytes) checked with max-file-size = 1024.",
      config="max-file-size = 1024\n")
def _file_over_size_budget() -> bytes:
    data = avalint.dumps(samples.cube())
    assert len(data) == 1513
    return data


# -- damaged files: what salvage rebuilds (SPEC §9) ------------------------------------------


def rigged_textured_cube() -> Model:
    """The skeleton with two textures: every kind of record a cut can fall in."""
    model = samples.with_textures(skeleton(), {1: samples.noise(6, 2, seed=7), 4: samples.gradient(8, 2)})
    model.bones = skeleton().bones
    return model


@case("damaged", "cut_in_header", "The first 7 bytes of the cube: the file ends inside its version, nothing can "
      "be kept and nothing is written.")
def _damaged_cut_in_header() -> bytes:
    return avalint.dumps(samples.cube())[:7]


@case("damaged", "cut_in_vertices", "The cube cut 7 bytes into vertex 5: vertices 0-4 are kept, the count of 8 is "
      "taken as right because the file does not end on its header id.")
def _damaged_cut_in_vertices() -> bytes:
    return avalint.dumps(samples.cube())[: L.HEADER_SIZE + L.COUNT_SIZE + 5 * L.VERTEX_SIZE + 7]


@case("damaged", "cut_in_texture_chunk", "The rigged textured cube cut 10 bytes into the texture chunk of patch 4: "
      "patches 0-3 are kept (patch 1 with its texture), the reserved field is written as zeros.")
def _damaged_cut_in_texture_chunk() -> bytes:
    model = rigged_textured_cube()
    return avalint.dumps(model)[: patch_offsets(model)[4] + L.PATCH_SIZE + L.TEXTURE_SIZE_FIELD + 10]


@case("damaged", "cut_in_reserved", "The cube cut 2 bytes into the reserved field: every patch is kept, the reserved "
      "field is written as zeros.")
def _damaged_cut_in_reserved() -> bytes:
    model = samples.cube()
    return avalint.dumps(model)[: patch_offsets(model)[-1] + 2]


@case("damaged", "cut_in_bone_name", "The rigged textured cube cut inside the name of bone 3 ('leg'): bones 0-2 are "
      "kept and the sibling flag of bone 1 ('arm'), which promised 'leg', is written 0 to close the tree.")
def _damaged_cut_in_bone_name() -> bytes:
    model = rigged_textured_cube()
    return avalint.dumps(model)[: bone_offsets(model)[3] + L.BONE_FLAGS_SIZE + 1]


@case("damaged", "cut_in_bone_vertices", "The skeleton cut inside the vertex list of its last bone: the bone is "
      "dropped (its count is too large for the bytes left, and the file does not end on its header id).")
def _damaged_cut_in_bone_vertices() -> bytes:
    model = skeleton()
    return avalint.dumps(model)[: bone_count_offset(model, 3) + 6]


@case("damaged", "cut_in_end_id", "The skeleton without the last byte: every record is kept, the end id is written "
      "as the header id.")
def _damaged_cut_in_end_id() -> bytes:
    return avalint.dumps(skeleton())[:-1]


@case("damaged", "cut_drops_dangling_patch", "A cube whose patch 2 names vertex 9 (of 8), cut inside its end id: the "
      "complete patch 2 is dropped too, its corners index no kept vertex.")
def _damaged_cut_drops_dangling_patch() -> bytes:
    model = samples.cube()
    corners = model.patches.corners.copy()
    corners[2, 2] = 9
    return avalint.dumps(with_patch_arrays(model, corners=corners))[:-2]


@case("damaged", "bad_magic", "The skeleton with a first byte of 0x00: the rest decodes fully, the magic is "
      "rewritten 'B'.")
def _damaged_bad_magic() -> bytes:
    return avalint.dumps(replace(skeleton(), magic=b"\0"))


@case("damaged", "version_7", "The cube declaring version 7: the rest decodes with the v1 layout, the version is "
      "rewritten 1.")
def _damaged_version_7() -> bytes:
    return avalint.dumps(replace(samples.cube(), version=7))


@case("damaged", "vertex_count_bit_flip", "The skeleton with a texture on its last patch, whose vertex count 8 had bit "
      "20 flipped (1048584): only 8 makes the file decode to its end id, so it is restored whole.")
def _damaged_vertex_count_bit_flip() -> bytes:
    model = samples.with_textures(skeleton(), {5: samples.gradient(8, 2)})
    model.bones = skeleton().bones
    return put_i32(avalint.dumps(model), L.HEADER_SIZE, 8 | 1 << 20)


@case("damaged", "vertex_count_settled_by_findings", "The cube with a vertex count of -1: 8 vertices work, and so "
      "do 124 (the patch records read as vertices, the height 0 of the last one as a patch count of 0). R16: read "
      "as 8 the file has no finding, as 124 it has 189 (unused and coincident vertices): restored to 8.")
def _damaged_vertex_count_settled_by_findings() -> bytes:
    return put_i32(avalint.dumps(samples.cube()), L.HEADER_SIZE, -1)


@case("damaged", "bone_vertex_count_ambiguous", "The cube rigged with a root listing every vertex but 1, then a bone "
      "'bonename' with a child, the root's vertex count -1: 7 works (vertex 1 in no bone, AVA505) and so does 8 "
      "(the next bone's progeny flag read as vertex 1, its sibling flag from its name, AVA501). One finding each: "
      "ambiguous under R16, the file is cut at the count and keeps no bone.")
def _damaged_bone_vertex_count_ambiguous() -> bytes:
    model = samples.cube()
    model.bones = [
        Bone(b"root", None, (0, 0, 0), (0, 0, 0), (0, 1, 0), [0, 2, 3, 4, 5, 6, 7]),
        Bone(b"bonename", 0, (1, 0, 0), (0, 0, 0), (0, 1, 0), []),
        Bone(b"leaf", 1, (0, 1, 0), (0, 0, 0), (0, 0, 1), []),
    ]
    return put_i32(avalint.dumps(model), bone_count_offset(model, 0), -1)


@case("damaged", "patch_count_negative", "The rigged textured cube with a patch count of -6: restored to 6.")
def _damaged_patch_count_negative() -> bytes:
    model = rigged_textured_cube()
    return put_i32(avalint.dumps(model), patch_count_offset(model), -6)


@case("damaged", "texture_size_too_large", "The rigged textured cube whose first texture size says 65536 more "
      "bytes than it holds: restored.")
def _damaged_texture_size_too_large() -> bytes:
    model = rigged_textured_cube()
    data = avalint.dumps(model)
    size = patch_offsets(model)[1] + L.PATCH_SIZE
    return put_i32(data, size, struct.unpack_from("<i", data, size)[0] + 65536)


@case("damaged", "bone_vertex_count_negative", "The skeleton whose bone 1 ('arm') lists -2 vertices: restored to 2.")
def _damaged_bone_vertex_count_negative() -> bytes:
    model = skeleton()
    return put_i32(avalint.dumps(model), bone_count_offset(model, 1), -2)


# -- interop vectors ---------------------------------------------------------------------------

INTEROP = {
    "one_patch": "One patch over four vertices, header id 11223344, no bones. `one_patch.annotated.txt` gives the "
    "offset and meaning of every byte; `tests/codec/test_offsets.py` checks the decoder against it.",
    "cube_textured": "A cube of six patches, two of them textured (6 x 3, and 130 x 2: wider than one packet).",
    "skeleton": "A 2 x 2 sheet of four patches with a four-bone tree (root, two children, a grandchild).",
}


# -- writing -------------------------------------------------------------------------------------


def config_path(path: Path) -> Path:
    """Where a corpus file's own configuration is, if it has one."""
    return path.with_name(f"{path.stem}.config.toml")


def settings_for(path: Path, extend_select: tuple[str, ...] = ()):
    """The settings ``avalint check --config NAME.config.toml`` uses for a corpus file (the defaults without one)."""
    from avalint.workspace.discovery import Source
    from avalint.workspace.planning import CommonOptions, plan

    config = config_path(path)
    common = CommonOptions(config=str(config)) if config.is_file() else CommonOptions(isolated=True)
    common = replace(common, extend_select=extend_select)
    return plan(common).settings_for(Source(str(path), str(path)))


def expectations(path: Path) -> list[dict]:
    """The findings of the default rule selection (under the file's own configuration), as the goldens record them."""
    from avalint.analysis.engine import check_file

    found = [{"code": d.code, "pointer": d.pointer, "offset": d.offset} for d in check_file(path, settings_for(path))]
    return sorted(found, key=lambda f: (f["offset"] is None, f["offset"] or 0, f["code"], f["pointer"]))


def expectations_text(found: list[dict]) -> str:
    """One finding a line, so a change in the rules reads as a small diff."""
    if not found:
        return "[]\n"
    return "[\n" + ",\n".join("  " + json.dumps(f) for f in found) + "\n]\n"


def golden_suffix(folder: str) -> str:
    """A damaged file's golden is its salvage report; every other file's, its findings."""
    return ".salvage.json" if folder == "damaged" else ".expected.json"


def salvage_report(path: Path) -> dict:
    """What ``avalint fix --salvage`` reports for a damaged file, and the size and digest of what it writes.

    The decoder's messages are left out (the codes, pointers and offsets say
    the same): rewording them is no change in what salvage does.
    """
    import hashlib

    from avalint.repair.salvage import salvage_bytes

    out, report = salvage_bytes(path.read_bytes())
    found = report.to_dict()
    for damage in found["damage"]:
        del damage["message"]
    found["salvaged"] = None if out is None else {"size": len(out), "sha256": hashlib.sha256(out).hexdigest()}
    return found


def salvage_text(path: Path) -> str:
    return json.dumps(salvage_report(path), indent=2, sort_keys=True) + "\n"


def readme_text() -> str:
    lines = [
        "# The avalint corpus",
        "",
        "Small AVA v1 files, named PngSuite style: a valid file says what it holds, an",
        "invalid file starts with the code of the defect it carries and says how it",
        "carries it. Beside every `NAME.ava` is `NAME.expected.json`, the findings of the",
        "default rule selection as a sorted list of `{code, pointer, offset}`",
        "(`tests/test_corpus.py` compares them exactly; valid files have none).",
        "",
        "Everything in `valid/`, `invalid/`, `damaged/` and this README is written by",
        "`python corpus/generate.py` (deterministic; `--check` compares without writing and",
        "exits 1 on any difference). Edit the generator, never the files. When a rule",
        "changes what it reports, re-run the generator and review the diff of the",
        "`.expected.json` files: that diff is the change in behaviour.",
        "",
        "Each invalid file is meant to carry one defect; its expected findings are",
        "whatever the default rules report, including the consequences of that defect",
        "(a cut file may leave vertices unused, three patches on one edge cannot all",
        "walk it in opposite directions).",
        "",
        "Special cases:",
        "",
        "- **AVA100** (unreadable-file) is about a path, not bytes, so no committed file",
        "  can carry it. `tests/test_corpus.py` makes the unreadable paths itself (a",
        "  missing file, a directory) and checks that they give AVA100.",
        "- **AVA214** (boundary-edge) is off by default: its file's default findings are",
        "  none, and the test checks that it fires when the code is selected. **AVA604**",
        "  (texture-not-power-of-two) is off by default in the same way.",
        "- **The budgets** (AVA601–AVA606) report nothing unless a limit is set: each of",
        "  their files has a `NAME.config.toml` beside it setting the limit, and its",
        "  expected findings are those of `avalint check --config NAME.config.toml NAME.ava`.",
        "",
    ]
    for folder, title in (("valid", "Valid files (`valid/`)"), ("invalid", "Invalid files (`invalid/`)")):
        lines += [f"## {title}", "", "| file | what it is |", "|---|---|"]
        for c in CASES:
            if c.folder == folder:
                lines.append(f"| `{c.name}.ava` | {c.description} |")
        lines.append("")
    lines += [
        "## Damaged files (`damaged/`)",
        "",
        "Files `avalint fix` refuses (AVA101–AVA104) and `avalint fix --salvage` rebuilds",
        "(SPEC §9): cut at every kind of record, or with one count corrupted. Beside each",
        "`NAME.ava` is `NAME.salvage.json`, the salvage report (what decoded, what was kept",
        "and dropped, the count corrected and the candidates tried) with the size and",
        "SHA-256 of the file salvage writes (`tests/salvage/test_damaged_corpus.py`",
        "compares them exactly).",
        "",
        "| file | what it is |",
        "|---|---|",
    ]
    lines += [f"| `{c.name}.ava` | {c.description} |" for c in CASES if c.folder == "damaged"]
    lines += [
        "",
        "## Interop vectors (`interop/`)",
        "",
        "Verbatim copies of the specification's examples (`spec/examples/`): each `.ava`",
        "with the `.json` of every decoded value (`tests/codec/test_interop.py` compares",
        "them bit for bit). Only their `.expected.json` files are generated.",
        "",
        "| file | what it is |",
        "|---|---|",
    ]
    for name, description in INTEROP.items():
        lines.append(f"| `{name}.ava` | {description} |")
    lines.append("")
    return "\n".join(lines)


def generate(out: Path, interop: Path = HERE / "interop") -> list[str]:
    """Write the whole corpus under ``out``; returns the problems found (empty when all is well)."""
    problems: list[str] = []
    names = [(c.folder, c.name) for c in CASES]
    duplicates = {n for n in names if names.count(n) > 1}
    if duplicates:
        raise SystemExit(f"duplicate corpus names: {sorted(duplicates)}")
    for folder in FOLDERS:
        (out / folder).mkdir(parents=True, exist_ok=True)
    made = {f"{c.folder}/{c.name}{suffix}" for c in CASES for suffix in (".ava", golden_suffix(c.folder))}
    made |= {f"{c.folder}/{c.name}.config.toml" for c in CASES if c.config is not None}
    for folder in FOLDERS:
        for stale in (out / folder).glob("*"):
            if f"{folder}/{stale.name}" not in made and stale.is_file():
                stale.unlink()  # a renamed or retired case
    targets: list[tuple[str, Path]] = []
    for c in CASES:
        path = out / c.folder / f"{c.name}.ava"
        path.write_bytes(c.build())
        if c.config is not None:
            config_path(path).write_text(c.config)
        targets.append((c.folder, path))
    if (out / "interop").resolve() != interop.resolve():
        (out / "interop").mkdir(parents=True, exist_ok=True)
    for source in sorted(interop.glob("*.ava")):
        targets.append(("interop", source))
    from avalint.analysis.engine import InternalError

    for folder, path in targets:
        if folder == "damaged":
            (out / folder / f"{path.stem}.salvage.json").write_text(salvage_text(path))
            continue
        try:
            found = expectations(path)
        except InternalError as error:
            problems.append(f"{folder}/{path.name}: {error}")
            continue
        if folder != "invalid" and found:
            problems.append(f"{folder}/{path.name} should have no findings, but has {found}")
        (out / folder / f"{path.stem}.expected.json").write_text(expectations_text(found))
    (out / "README.md").write_text(readme_text())
    return problems


def generated_files(root: Path) -> dict[str, bytes]:
    """The files of a corpus that the generator owns, by path relative to ``root``."""
    files = {}
    for folder in FOLDERS:
        for path in sorted((root / folder).glob("*")):
            # Hidden entries are not the generator's (`avalint check` run here leaves .avalint_cache/).
            if path.is_file() and not path.name.startswith("."):
                files[f"{folder}/{path.name}"] = path.read_bytes()
    for path in sorted((root / "interop").glob("*.expected.json")):
        files[f"interop/{path.name}"] = path.read_bytes()
    if (root / "README.md").exists():
        files["README.md"] = (root / "README.md").read_bytes()
    return files


def differences(fresh: Path, committed: Path) -> list[str]:
    """What differs between a freshly generated corpus and the committed one."""
    new, old = generated_files(fresh), generated_files(committed)
    found = []
    for name in sorted(new.keys() | old.keys()):
        if name not in old:
            found.append(f"{name}: missing from the committed corpus")
        elif name not in new:
            found.append(f"{name}: committed, but the generator does not make it")
        elif new[name] != old[name]:
            found.append(f"{name}: differs from what the generator makes")
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if the committed corpus differs")
    parser.add_argument("--out", type=Path, default=HERE, help="where to write (default: this directory)")
    args = parser.parse_args(argv)
    if args.check:
        with tempfile.TemporaryDirectory() as tmp:
            fresh = Path(tmp)
            problems = generate(fresh)
            problems += differences(fresh, HERE)
    else:
        if args.out.resolve() != HERE and (HERE / "interop").is_dir():
            shutil.copytree(HERE / "interop", args.out / "interop", dirs_exist_ok=True)
        problems = generate(args.out)
    for problem in problems:
        print(problem, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

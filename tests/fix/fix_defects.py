"""Files with one fixable defect each, and the packings that damage a texture without changing its pixels.

Every builder starts from a clean model of ``avalint.format.samples`` and returns the
encoded bytes; ``DEFECTS`` maps each fixable code of the catalog to one.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.encode import dumps
from avalint.format.model import Model, Patches, Texture

MAX_PACKET = rle.MAX_PACKET


# -- packings ------------------------------------------------------------------


def _literal(data: bytes) -> bytes:
    out = bytearray()
    for start in range(0, len(data), MAX_PACKET):
        piece = data[start:start + MAX_PACKET]
        out.append(len(piece) - 1)
        out += piece
    return bytes(out)


def literal_rows(planes: np.ndarray) -> bytes:
    """Each channel row packed as literals only: valid (R11), rarely the shortest."""
    return b"".join(_literal(row.tobytes()) for row in planes)


def stream_packed(planes: np.ndarray) -> bytes:
    """All channel rows packed as one continuous PackBits stream: runs cross row ends (AVA301)."""
    data = planes.tobytes()
    out = bytearray()
    literal = bytearray()
    i = 0
    while i < len(data):
        run = 1
        while i + run < len(data) and run < MAX_PACKET and data[i + run] == data[i]:
            run += 1
        if run >= 2:
            if literal:
                out += _literal(bytes(literal))
                literal.clear()
            out += bytes([(1 - run) & 0xFF, data[i]])
            i += run
        else:
            literal.append(data[i])
            i += 1
    if literal:
        out += _literal(bytes(literal))
    return bytes(out)


def packet_starts(chunk: bytes) -> list[int]:
    """Offsets of the control bytes of a chunk read as one stream of packets."""
    starts, i = [], 0
    while i < len(chunk):
        starts.append(i)
        n = chunk[i] - 256 if chunk[i] > 127 else chunk[i]
        i += 1 + (n + 1 if n >= 0 else (0 if n == -128 else 1))
    return starts


def with_noops(chunk: bytes, at: list[int]) -> bytes:
    """The −128 no-op control byte inserted before the packets at these offsets (AVA302)."""
    out = bytearray(chunk)
    for offset in sorted(set(at), reverse=True):
        out[offset:offset] = b"\x80"
    return bytes(out)


def canonical(pixels: np.ndarray) -> bytes:
    return rle.encode_rows(rle.pixels_to_planes(pixels))


# -- models --------------------------------------------------------------------


def with_chunk(model: Model, index: int, width: int, height: int, chunk: bytes) -> Model:
    """``model`` with patch ``index`` carrying a stored texture chunk, as a decoder would hold it."""
    textures = dict(model.patches.textures)
    textures[index] = Texture(width, height, chunk)
    patches = Patches(model.patches.corners, model.patches.controls, model.patches.attributes, textures)
    return replace(model, patches=patches)


def boned_cube() -> Model:
    """A cube whose eight vertices belong to two bones (a root and its child)."""
    model = samples.cube()
    model.bones = samples.bones_covering(8, 2)
    return model


def uniform_pixels(width: int = 4, height: int = 2, value: int = 7) -> np.ndarray:
    return np.full((height, width, 4), value, np.uint8)


def _grid_with(mutate) -> bytes:
    model = samples.grid(2, 1)
    mutate(model)
    return dumps(model)


def end_id() -> bytes:
    return dumps(replace(boned_cube(), end_id=b"XXXX"))


def trailing() -> bytes:
    return dumps(replace(boned_cube(), trailing=b"junk"))


def corner_out_of_range() -> bytes:
    def mutate(model):
        model.patches.corners[1, 2] = 99

    return _grid_with(mutate)


def duplicate_patch() -> bytes:
    model = samples.grid(2, 1)
    patches = model.patches
    model = replace(model, patches=Patches(
        np.vstack([patches.corners, patches.corners[:1]]),
        np.concatenate([patches.controls, patches.controls[:1]]),
        np.concatenate([patches.attributes, patches.attributes[:1]]),
    ))
    return dumps(model)


def unused_vertex() -> bytes:
    model = samples.grid(1, 1)
    return dumps(replace(model, vertices=np.vstack([model.vertices, [[5.0, 5.0, 5.0]]])))


def coincident_vertices() -> bytes:
    """Patch 1 of a 2 x 1 grid uses a copy of the shared vertex 1 instead of vertex 1."""
    model = samples.grid(2, 1)
    vertices = np.vstack([model.vertices, model.vertices[1:2]])
    corners = model.patches.corners.copy()
    corners[1][corners[1] == 1] = len(vertices) - 1
    patches = Patches(corners, model.patches.controls, model.patches.attributes)
    return dumps(replace(model, vertices=vertices, patches=patches))


def edge_crack() -> bytes:
    def mutate(model):
        # Patch 1's edge 3 (p13 -> p1) is shared with patch 0; move its interior point p9.
        from avalint.format.codec.layout import CONTROL_INDEX

        model.patches.controls[1, CONTROL_INDEX["p9"], 2] += 0.25

    return _grid_with(mutate)


def rle_overrun() -> bytes:
    pixels = uniform_pixels()
    chunk = stream_packed(rle.pixels_to_planes(pixels))
    return dumps(with_chunk(samples.grid(1, 1), 0, 4, 2, chunk))


def rle_overrun_unfixable() -> bytes:
    """A run past its row that the continuous stream does not make exact either (no safe fix)."""
    chunk = stream_packed(rle.pixels_to_planes(uniform_pixels())) + b"\x00\x07"
    return dumps(with_chunk(samples.grid(1, 1), 0, 4, 2, chunk))


def rle_noop() -> bytes:
    pixels = samples.gradient(5, 3)
    return dumps(with_chunk(samples.grid(1, 1), 0, 5, 3, with_noops(canonical(pixels), [0])))


def rle_truncated() -> bytes:
    pixels = samples.gradient(5, 3)
    return dumps(with_chunk(samples.grid(1, 1), 0, 5, 3, canonical(pixels)[:-3]))


def rle_slack() -> bytes:
    pixels = samples.gradient(5, 3)
    return dumps(with_chunk(samples.grid(1, 1), 0, 5, 3, canonical(pixels) + b"\x00\x01"))


def texture_dimensions() -> bytes:
    return dumps(with_chunk(samples.grid(1, 1), 0, -2, 3, b"\x01\x02\x03"))


def rle_not_canonical() -> bytes:
    pixels = uniform_pixels(6, 2)
    return dumps(with_chunk(samples.grid(1, 1), 0, 6, 2, literal_rows(rle.pixels_to_planes(pixels))))


def color_out_of_range() -> bytes:
    def mutate(model):
        model.patches.attributes[0, 2] = 1.5  # color red

    return _grid_with(mutate)


def negative_attribute() -> bytes:
    def mutate(model):
        model.patches.attributes[1, 4] = -0.5  # roughness

    return _grid_with(mutate)


def bone_flag_value() -> bytes:
    model = boned_cube()
    model.bones[0] = replace(model.bones[0], stored_flags=(2, 0))
    return dumps(model)


def _boned(vertices_of_bone_1) -> bytes:
    model = boned_cube()
    model.bones[1] = replace(model.bones[1], vertices=np.array(vertices_of_bone_1, np.int32))
    return dumps(model)


def bone_vertex_out_of_range() -> bytes:
    return _boned([4, 5, 6, 7, 42])


def bone_vertex_duplicate() -> bytes:
    return _boned([4, 5, 5, 6, 7, 4])


def vertex_multiple_bones() -> bytes:
    return _boned([3, 4, 5, 6, 7])


# code -> (builder, applicability of its fix)
DEFECTS = {
    "AVA105": (end_id, "safe"),
    "AVA106": (trailing, "unsafe"),
    "AVA201": (corner_out_of_range, "unsafe"),
    "AVA204": (duplicate_patch, "unsafe"),
    "AVA205": (unused_vertex, "unsafe"),
    "AVA206": (coincident_vertices, "unsafe"),
    "AVA211": (edge_crack, "unsafe"),
    "AVA301": (rle_overrun, "safe"),
    "AVA302": (rle_noop, "safe"),
    "AVA303": (rle_truncated, "unsafe"),
    "AVA304": (rle_slack, "unsafe"),
    "AVA305": (texture_dimensions, "unsafe"),
    "AVA307": (rle_not_canonical, "safe"),
    "AVA402": (color_out_of_range, "unsafe"),
    "AVA403": (negative_attribute, "unsafe"),
    "AVA501": (bone_flag_value, "safe"),
    "AVA502": (bone_vertex_out_of_range, "unsafe"),
    "AVA503": (bone_vertex_duplicate, "safe"),
    "AVA504": (vertex_multiple_bones, "unsafe"),
}

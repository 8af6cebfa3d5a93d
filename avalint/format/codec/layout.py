"""The AVA v1 byte layout, declared once for both directions (SPEC §1).

Every integer is ``<i4`` and every float ``<f4``; there is no padding (R1), so
the fixed records are described by packed numpy structured dtypes that the
decoder reads with ``frombuffer`` and the encoder writes with ``tobytes``.
"""

from __future__ import annotations

import numpy as np

from avalint.core.limits import DEFAULT_MAX_TEXTURE_PIXELS as DEFAULT_MAX_TEXTURE_PIXELS
from avalint.core.limits import RLE_MAX_EXPANSION as RLE_MAX_EXPANSION

MAGIC = b"B"
VERSION = 1

# The file's sections in file order, each named as the root of the pointers into it (SPEC §1, §3):
# the decoder reads them, the encoder writes them and ``avalint.format.pointer`` locates them in this order.
SECTIONS: tuple[str, ...] = ("header", "vertices", "patches", "reserved", "bones", "end_id", "trailing")

HEADER_SIZE = 9  # magic (1) + id (4) + version (4)
COUNT_SIZE = 4
RESERVED_SIZE = 4
END_ID_SIZE = 4

VERTEX_DTYPE = np.dtype(("<f4", (3,)))
VERTEX_SIZE = VERTEX_DTYPE.itemsize  # 12

# R6: the non-corner grid points, in ascending grid order.
CONTROL_NAMES: tuple[str, ...] = (
    "p2", "p3", "p5", "p6", "p7", "p8", "p9", "p10", "p11", "p12", "p14", "p15",
)
CONTROL_INDEX = {name: i for i, name in enumerate(CONTROL_NAMES)}

# R7: sixteen f32 attributes, in file order.
ATTRIBUTE_NAMES: tuple[str, ...] = (
    "color_b", "color_g", "color_r",
    "ambiance", "roughness", "roughness_scale", "reflectivity",
    "transp_b", "transp_g", "transp_r",
    "refraction",
    "spec_b", "spec_g", "spec_r",
    "spec_size", "spec_intensity",
)
ATTRIBUTE_INDEX = {name: i for i, name in enumerate(ATTRIBUTE_NAMES)}

# The fixed part of a patch record (232 bytes); the texture chunk, if any, follows.
PATCH_DTYPE = np.dtype(
    [
        ("corners", "<i4", (4,)),
        ("controls", "<f4", (12, 3)),
        ("attributes", "<f4", (16,)),
        ("width", "<i4"),
        ("height", "<i4"),
    ]
)
PATCH_SIZE = PATCH_DTYPE.itemsize  # 232
assert PATCH_SIZE == 232


def _fields(dtype: np.dtype) -> dict[str, tuple[int, int]]:
    """(offset, size) of each field of a structured dtype, in record order."""
    assert dtype.fields is not None
    return {name: (int(spec[1]), spec[0].itemsize) for name, spec in dtype.fields.items()}


PATCH_FIELD_OFFSETS = {name: at for name, (at, _) in _fields(PATCH_DTYPE).items()}  # 0, 16, 160, 224, 228
PATCH_FIELD_SIZES = {name: size for name, (_, size) in _fields(PATCH_DTYPE).items()}  # 16, 144, 64, 4, 4
ATTRIBUTE_SIZE = PATCH_FIELD_SIZES["attributes"] // len(ATTRIBUTE_NAMES)  # 4: one f32
TEXTURE_SIZE_FIELD = 4  # R8: present only when (width, height) != (0, 0)

# Grid positions (row-major p1..p16, 0-based) of the stored points.
CORNER_GRID = (0, 3, 15, 12)
CONTROL_GRID = (1, 2, 4, 5, 6, 7, 8, 9, 10, 11, 13, 14)

# R9: the four boundary curves, each walked from one stored corner to the next,
# with the control-array indices of their interior points in walking order.
EDGE_CORNERS = ((0, 1), (1, 2), (2, 3), (3, 0))
EDGE_INTERIOR = (
    (CONTROL_INDEX["p2"], CONTROL_INDEX["p3"]),
    (CONTROL_INDEX["p8"], CONTROL_INDEX["p12"]),
    (CONTROL_INDEX["p15"], CONTROL_INDEX["p14"]),
    (CONTROL_INDEX["p9"], CONTROL_INDEX["p5"]),
)

# The fixed part of a bone record around its variable-length name.
BONE_FLAGS_DTYPE = np.dtype([("progeny", "<i4"), ("sibling", "<i4")])
BONE_TRANSFORM_DTYPE = np.dtype(
    [("translate", "<f4", (3,)), ("rotate", "<f4", (3,)), ("roll", "<f4", (3,)), ("count", "<i4")]
)
BONE_FLAGS_SIZE = BONE_FLAGS_DTYPE.itemsize  # 8
# progeny (0, 4), sibling (4, 4): (offset, size) from the start of the record (R12).
BONE_FLAGS_FIELDS = _fields(BONE_FLAGS_DTYPE)
BONE_FLAGS_OFFSETS = {name: at for name, (at, _) in BONE_FLAGS_FIELDS.items()}
BONE_TRANSFORM_SIZE = BONE_TRANSFORM_DTYPE.itemsize  # 40
# translate 0, rotate 12, roll 24, count 36: from the start of the transform (the byte after the name's NUL).
BONE_TRANSFORM_OFFSETS = {name: at for name, (at, _) in _fields(BONE_TRANSFORM_DTYPE).items()}
BONE_MIN_SIZE = BONE_FLAGS_SIZE + 1 + BONE_TRANSFORM_SIZE  # empty name: 49 bytes


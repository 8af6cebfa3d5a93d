"""Offsets: every field annotated in one_patch.annotated.txt is where the decoder says it is.

Each annotation line is ``OFFSET  HEX BYTES  description``; the description
is mapped to the field's RFC 6901 pointer (SPEC §3), and both the pointer
locator and the decoded layout must give the annotated offset and length.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import avalint
from avalint.format.codec import layout as L
from avalint.format.pointer import locate

INTEROP = Path(__file__).resolve().parent.parent.parent / "corpus" / "interop"
LINE = re.compile(r"^(?P<offset>[0-9a-f]{6})  (?P<hex>(?:[0-9a-f]{2} )*[0-9a-f]{2})\s+(?P<what>\S.*)$")


def pointer_of(what: str) -> str:
    """The pointer of an annotated field (one_patch has a single patch, patch 0)."""
    fixed = {
        "magic": "/header/magic",
        "header id": "/header/id",
        "version": "/header/version",
        "vertex count": "/vertices",
        "patch count": "/patches",
        "corners": "/patches/0/corners",
        "texture width": "/patches/0/texture/width",
        "texture height": "/patches/0/texture/height",
        "reserved": "/reserved",
        "end id": "/end_id",
    }
    for prefix, pointer in fixed.items():
        if what.startswith(prefix):
            return pointer
    if match := re.match(r"vertex (\d+) ", what):
        return f"/vertices/{match[1]}"
    if match := re.match(r"control (p\d+) ", what):
        return f"/patches/0/controls/{match[1]}"
    if match := re.match(r"attribute (\w+) =", what):
        return f"/patches/0/attributes/{match[1]}"
    raise AssertionError(f"unannotated field: {what!r}")


def annotated_fields() -> list[tuple[int, bytes, str, str]]:
    rows = []
    for line in (INTEROP / "one_patch.annotated.txt").read_text().splitlines():
        match = LINE.match(line)
        assert match, f"unparsed annotation line: {line!r}"
        rows.append((int(match["offset"], 16), bytes.fromhex(match["hex"]), match["what"], pointer_of(match["what"])))
    return rows


DATA = (INTEROP / "one_patch.ava").read_bytes()
MODEL = avalint.loads(DATA)
ANNOTATIONS = annotated_fields()


def test_the_annotations_cover_the_file_contiguously():
    position = 0
    for offset, raw, what, _ in ANNOTATIONS:
        assert offset == position, what
        assert DATA[offset:offset + len(raw)] == raw, what
        position += len(raw)
    assert position == len(DATA)
    assert len(ANNOTATIONS) == 1 + 1 + 1 + 1 + 4 + 1 + 1 + 12 + 16 + 2 + 1 + 1


@pytest.mark.parametrize("offset,raw,what,pointer", ANNOTATIONS, ids=[a[2] for a in ANNOTATIONS])
def test_the_locator_gives_the_annotated_offset(offset, raw, what, pointer):
    assert locate(MODEL, pointer) == (offset, len(raw))


def test_the_layout_gives_the_annotated_offsets():
    where = {pointer: offset for offset, _, _, pointer in ANNOTATIONS}
    layout = MODEL.layout
    assert layout.size == len(DATA)
    assert layout.vertex_count_offset == where["/vertices"]
    assert layout.vertices_offset == where["/vertices/0"]
    assert layout.patch_count_offset == where["/patches"]
    assert layout.patch_offsets.tolist() == [where["/patches/0/corners"]]
    assert layout.texture_size_offsets == {}  # R8: (0, 0) has no size field
    assert layout.reserved_offset == where["/reserved"]
    assert layout.bones == []
    assert layout.end_id_offset == where["/end_id"]
    assert layout.trailing_offset is None
    # Every field after the magic starts at an odd offset (R1: no padding).
    assert all(offset % 2 == 1 for offset, _, _, pointer in ANNOTATIONS if pointer != "/header/magic")


def test_each_corner_is_located_inside_the_corners_field():
    base = locate(MODEL, "/patches/0/corners")[0]
    for k in range(4):
        assert locate(MODEL, f"/patches/0/corners/{k}") == (base + 4 * k, 4)
        assert int.from_bytes(DATA[base + 4 * k:base + 4 * k + 4], "little") == MODEL.patches[0].corners[k]


def test_decoded_values_match_the_annotated_bytes():
    """The layout offsets and the decoded arrays say the same as the bytes at those offsets."""
    import numpy as np

    where = {pointer: (offset, raw) for offset, raw, _, pointer in ANNOTATIONS}
    for index, vertex in enumerate(MODEL.vertices):
        assert vertex.astype("<f4").tobytes() == where[f"/vertices/{index}"][1]
    for index, name in enumerate(L.CONTROL_NAMES):
        assert MODEL.patches.controls[0, index].astype("<f4").tobytes() == where[f"/patches/0/controls/{name}"][1]
    for index, name in enumerate(L.ATTRIBUTE_NAMES):
        raw = where[f"/patches/0/attributes/{name}"][1]
        assert np.frombuffer(raw, "<f4")[0] == MODEL.patches.attributes[0, index]
    assert MODEL.header_id == where["/header/id"][1]
    assert MODEL.effective_end_id == where["/end_id"][1]

"""A corrupted count (SPEC §9): restored exactly when the structure makes it unique, else cut at the count.

The oracle tries every value the bytes allow for the damaged field and keeps
those for which the file works (§9: decodes completely, every corner and bone
vertex index in range, end id = header id, nothing after it). Salvage, which
decodes at most 64 candidates, must agree with it.
"""

from __future__ import annotations

import struct

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import avalint
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.model import Bone
from avalint.repair.salvage import MAX_DECODED, MAX_WALKED, WALK_BUDGET, salvage_bytes
from tests.salvage.models import models
from tests.salvage.oracle import Layout, assert_keeps, complete_records, with_i32

RECORD = {"/vertices": L.VERTEX_SIZE, "/patches": L.PATCH_SIZE}


def record_size(pointer: str) -> int:
    return RECORD.get(pointer, 1 if pointer.endswith("/size") else 4)


def works(data: bytes) -> bool:
    model = avalint.loads(data)
    if not model.complete or model.trailing or model.effective_end_id != model.header_id:
        return False
    count = len(model.vertices)
    indices = [model.patches.corners.ravel(), *(bone.vertices for bone in model.bones)]
    return all(((values >= 0) & (values < count)).all() for values in indices)


def working_values(damaged: bytes, offset: int, pointer: str) -> list[int]:
    return [value for value in range(len(damaged) // record_size(pointer) + 1)
            if works(with_i32(damaged, offset, value))]


def stops_at(data: bytes, pointer: str) -> bool:
    stops = [a for a in avalint.loads(data).decoder_anomalies if a.code in ("AVA103", "AVA104")]
    return bool(stops) and stops[-1].pointer == pointer


@pytest.mark.slow
@settings(max_examples=80)
@given(models(in_range=True), st.data())
def test_a_corrupted_count_is_restored_exactly_when_the_structure_makes_it_unique(model, data):
    raw = avalint.dumps(model)
    pointer, offset = data.draw(st.sampled_from(Layout.of(model).count_fields(model)))
    original = struct.unpack_from("<i", raw, offset)[0]
    value = data.draw(st.sampled_from([-1, -(2**31), 2**31 - 1, len(raw) // record_size(pointer) + 1]))
    damaged = with_i32(raw, offset, value)
    assume(stops_at(damaged, pointer))  # R13a may read a broken first bone as trailing data instead
    working = working_values(damaged, offset, pointer)
    result = avalint.fix(damaged, salvage=True)
    report = result.salvage
    assert report.search is not None and report.search.decoded <= MAX_DECODED
    if working == [original]:
        assert result.data == raw
        assert report.correction.corrected == original and report.exit_status == 0
    else:
        assert report.correction is None and report.exit_status == 1
        assert_keeps(model, result.data, complete_records(model, offset, vertices_fit=False))


def test_the_cube_with_a_bad_patch_count_is_restored():
    raw = avalint.dumps(samples.cube())
    offset = Layout.of(samples.cube()).patch_count
    out, report = salvage_bytes(with_i32(raw, offset, -5))
    assert out == raw
    assert (report.correction.pointer, report.correction.stored, report.correction.corrected) == ("/patches", -5, 6)


def test_two_working_vertex_counts_are_ambiguous_and_the_file_is_cut_at_the_count():
    # The cube's 6 untextured patches take 1392 bytes, a multiple of 12: read as 116 more vertices, the
    # last patch's height (0) is a patch count, and the file decodes too. §9 then takes neither.
    raw = avalint.dumps(samples.cube())
    out, report = salvage_bytes(with_i32(raw, L.HEADER_SIZE, -1))
    assert report.search.working == 2 and report.correction is None
    assert report.search.values == (8, 8 + 1392 // L.VERTEX_SIZE)  # the true count, then patches read as vertices
    assert_keeps(samples.cube(), out, complete_records(samples.cube(), L.HEADER_SIZE, vertices_fit=False))


# -- crafted files: the search is bounded by counts, whatever the bytes ------------------------------


def sibling_chain(count: int) -> list[Bone]:
    """``count`` roots, each the next sibling of the one before, with empty names and no vertices."""
    return [Bone(b"", None) for _ in range(count)]


def test_a_repeating_bone_pattern_cannot_make_the_search_decode_more_than_64():
    # The last patch's texture is followed by 2 000 identical bones, each the next sibling of the one
    # before: a chunk that ends 4 bytes before any of them leaves a tree that closes on the end id, so
    # every bone start works. Far more than 64 candidates survive the cheap checks.
    model = samples.with_textures(samples.cube(), {5: samples.gradient(4, 2)})
    model.bones = sibling_chain(2000)
    raw = avalint.dumps(model)
    damaged = with_i32(raw, Layout.of(model).texture_size_fields[5], -1)
    out, report = salvage_bytes(damaged)
    assert report.search.decoded <= MAX_DECODED and report.correction is None
    assert "more than 64" in report.search.verdict and report.search.working == 2  # decoded until shown ambiguous
    assert report.search.walked <= MAX_WALKED
    assert_keeps(model, out, complete_records(model, Layout.of(model).texture_size_fields[5]))


def test_all_zero_bytes_after_a_bad_count_are_searched_within_the_bounds():
    for body in (bytes(200_000), b"\x01\x00\x00\x00" * 50_000, bytes(range(256)) * 800):
        damaged = b"B" + bytes(4) + struct.pack("<ii", 1, -1) + body + bytes(4)
        out, report = salvage_bytes(damaged)
        assert report.search.decoded <= MAX_DECODED
        assert report.search.walked <= MAX_WALKED
        assert avalint.loads(out).complete


def test_a_negative_count_in_a_file_cut_short_is_cut_at_the_count():
    model = samples.cube()
    raw = with_i32(avalint.dumps(model), Layout.of(model).patch_count, -1)[:-10]
    out, report = salvage_bytes(raw)
    assert report.search is None and "no cut can make" in report.notes[0]
    assert_keeps(model, out, complete_records(model, Layout.of(model).patch_count))


@pytest.mark.parametrize("textured", [range(1, 256, 2), range(5, 60)], ids=["every-other", "then-untextured"])
def test_a_texture_size_with_more_records_after_it_than_a_walk_reads_is_restored(textured):
    # 250 patch records follow the damaged chunk (every other one textured, or the first 54 and then
    # none): more than one walk reads anew (WALK_BUDGET), and the chunks leave room for far more than 64
    # later record starts to be candidates. Those are in step with the true records: the records the
    # true candidate read decide them, so few survive to be decoded and the one that works is found.
    textures = {index: samples.mixed(12, 6, seed=index) for index in textured}
    model = samples.with_textures(samples.grid(16, 16), textures)
    model.bones = samples.bones_covering(len(model.vertices), 1)
    raw = avalint.dumps(model)
    assert len(model.patches) - 6 > WALK_BUDGET
    offset = Layout.of(model).texture_size_fields[5]
    result = avalint.fix(with_i32(raw, offset, -7), salvage=True)
    assert result.data == raw and result.salvage.exit_status == 0
    assert result.salvage.correction.corrected == struct.unpack_from("<i", raw, offset)[0]
    assert result.salvage.search.decoded <= MAX_DECODED


@pytest.mark.parametrize("body", [bytes(200_000), (bytes(232) + struct.pack("<ii", 1, 1)) * 800],
                         ids=["zeros", "textured-records"])
def test_crafted_bytes_after_a_bad_texture_size_are_searched_within_the_bounds(body):
    # Every offset of the body is a candidate chunk end, and every record read there fits.
    head = b"B" + bytes(4) + struct.pack("<ii", 1, 1) + bytes(12) + struct.pack("<i", 3)
    damaged = head + bytes(224) + struct.pack("<iii", 1, 1, -1) + body + bytes(4)
    out, report = salvage_bytes(damaged)
    assert report.search.considered > 100_000
    assert report.search.decoded <= MAX_DECODED and report.search.walked <= MAX_WALKED
    assert avalint.loads(out).complete


EMPTY_BONE = struct.pack("<ii", 0, 1) + b"\0" + bytes(40)  # no child, a next sibling, no name, no vertices
ONE_VERTEX = b"B" + bytes(4) + struct.pack("<ii", 1, 1) + bytes(12)
BEFORE_COUNT = {"/patches": ONE_VERTEX, "/bones/0/vertices": ONE_VERTEX + bytes(8) + EMPTY_BONE[:-4]}


@pytest.mark.parametrize("pointer", list(BEFORE_COUNT))
@pytest.mark.parametrize("body", [bytes(200_000), EMPTY_BONE * 4000 + struct.pack("<ii", 0, 0) + b"\0" + bytes(40)],
                         ids=["zeros", "sibling-bones"])
def test_crafted_bytes_after_a_bad_patch_or_bone_count_are_searched_within_the_bounds(pointer, body):
    damaged = BEFORE_COUNT[pointer] + struct.pack("<i", -1) + body + bytes(4)
    out, report = salvage_bytes(damaged)
    assert report.search.pointer == pointer
    assert report.search.decoded <= MAX_DECODED and report.search.walked <= MAX_WALKED
    assert avalint.loads(out).complete

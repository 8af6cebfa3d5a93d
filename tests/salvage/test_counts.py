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
from avalint.repair.salvage import MAX_DECODED, MAX_WALKED, WALK_BUDGET, Candidate, salvage_bytes
from tests.salvage.models import models, tidy_models, tied_bones, tied_rigs
from tests.salvage.oracle import Layout, assert_keeps, complete_records, findings, r16_choice, with_i32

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


CORRUPTIONS = (-1, -(2**31), 2**31 - 1)


def corrupted(data, model, pointer: str | None = None) -> tuple[bytes, str, int, int]:
    """``dumps(model)`` with one count field corrupted (``pointer``, or any): (bytes, pointer, offset, the
    true value)."""
    raw = avalint.dumps(model)
    fields = [field for field in Layout.of(model).count_fields(model) if pointer in (None, field[0])]
    pointer, offset = data.draw(st.sampled_from(fields))
    value = data.draw(st.sampled_from([*CORRUPTIONS, len(raw) // record_size(pointer) + 1]))
    return with_i32(raw, offset, value), pointer, offset, struct.unpack_from("<i", raw, offset)[0]


@pytest.mark.slow
@settings(max_examples=80)
@given(models(in_range=True), st.data())
def test_a_corrupted_count_is_restored_exactly_when_the_structure_and_r16_single_it_out(model, data):
    raw = avalint.dumps(model)
    damaged, pointer, offset, _ = corrupted(data, model)
    assume(stops_at(damaged, pointer))  # R13a may read a broken first bone as trailing data instead
    working = working_values(damaged, offset, pointer)
    assume(len(working) <= MAX_DECODED)  # beyond the bound §9 takes none, whatever R16 would say
    chosen, counts = r16_choice(damaged, offset, working)
    out, report = salvage_bytes(damaged)
    assert report.search is not None and report.search.decoded <= MAX_DECODED
    assert report.search.values == tuple(working)
    if counts:  # several work: each is listed with its findings, as the engine counts them, or (a reading
        # that cannot be taken once it has more than the fewest) with how many it has at least
        fewest = min(counts.values())
        for c in report.search.candidates:
            assert c.findings == counts[c.value] if not c.at_least else counts[c.value] >= c.findings > fewest
        assert chosen is not None or not any(c.at_least for c in report.search.candidates)
    if chosen is not None:
        assert out == with_i32(damaged, offset, chosen)
        assert report.correction.corrected == chosen and report.exit_status == 0
    else:  # none works, or the fewest findings are shared: never a guess, the file is cut at the count
        assert report.correction is None and report.exit_status == 1 and report.outcome == "cut"
        assert_keeps(model, out, complete_records(model, offset, vertices_fit=False))
    del raw


@settings(max_examples=60)
@given(tidy_models(), st.data())
def test_a_restored_count_never_gives_more_findings_than_the_original(model, data):
    raw = avalint.dumps(model)
    damaged, pointer, _, _ = corrupted(data, model)
    assume(stops_at(damaged, pointer))
    out, report = salvage_bytes(damaged)
    if report.outcome == "restored":
        assert findings(out) <= findings(raw)


@settings(max_examples=60)
@given(st.one_of(tied_rigs().map(lambda model: (model, "/bones/0/vertices")),
                 models(in_range=True).map(lambda model: (model, None))), st.data())
def test_a_count_whose_readings_tie_is_reported_ambiguous_and_never_guessed(rig, data):
    model, field = rig
    damaged, pointer, offset, _ = corrupted(data, model, field)
    assume(stops_at(damaged, pointer))
    out, report = salvage_bytes(damaged)
    listed = report.candidates
    bounded = report.search is not None and report.search.verdict.startswith(("more than", "the walks"))
    if len(listed) < 2 or bounded:  # one reading, or the bounds left some undecided: no choice to make
        return
    fewest = min(findings(with_i32(damaged, offset, c.value)) for c in listed)
    tied = [c.value for c in listed if findings(with_i32(damaged, offset, c.value)) == fewest]
    if len(tied) > 1:
        assert report.correction is None and report.outcome == "cut" and "ambiguous" in report.search.verdict
    else:
        assert report.outcome == "restored" and report.correction.corrected == tied[0]


def test_the_cube_with_a_bad_patch_count_is_restored():
    raw = avalint.dumps(samples.cube())
    offset = Layout.of(samples.cube()).patch_count
    out, report = salvage_bytes(with_i32(raw, offset, -5))
    assert out == raw
    assert (report.correction.pointer, report.correction.stored, report.correction.corrected) == ("/patches", -5, 6)


def test_two_working_vertex_counts_are_settled_by_their_findings():
    # The cube's 6 untextured patches take 1392 bytes, a multiple of 12: read as 116 more vertices, the
    # last patch's height (0) is a patch count, and the file decodes too. R16: the true reading has no
    # finding; the other one has 124 unused vertices and 65 coincident ones.
    raw = avalint.dumps(samples.cube())
    out, report = salvage_bytes(with_i32(raw, L.HEADER_SIZE, -1))
    assert out == raw and report.outcome == "restored" and report.correction.corrected == 8
    assert report.candidates == (Candidate(8, 0), Candidate(8 + 1392 // L.VERTEX_SIZE, 1, at_least=True))
    assert "working candidates: 8 (0 findings), 124 (at least 1 finding)" in report.lines()
    assert findings(with_i32(raw, L.HEADER_SIZE, 124)) == 189  # counted no further than it needs to be


def test_readings_with_as_many_findings_are_ambiguous_and_the_file_is_cut_at_the_count():
    model = tied_bones()
    offset = Layout.of(model).bone_count_fields[0]
    damaged = with_i32(avalint.dumps(model), offset, -1)
    assert [findings(with_i32(damaged, offset, value)) for value in (7, 8)] == [1, 1]
    out, report = salvage_bytes(damaged)
    assert report.correction is None and report.outcome == "cut" and report.exit_status == 1
    assert report.candidates == (Candidate(7, 1), Candidate(8, 1))
    assert "ambiguous" in report.search.verdict and "working candidates: 7 (1 finding), 8 (1 finding)" in report.lines()
    assert_keeps(model, out, complete_records(model, offset))


def test_the_settings_of_the_run_do_not_reach_a_candidates_check():
    # max-vertices = 10 would be one more finding for the 124-vertex reading only: R16 leaves group 6 out,
    # and the settings of the run do not reach the candidates' check.
    raw = avalint.dumps(samples.cube())
    result = avalint.fix(with_i32(raw, L.HEADER_SIZE, -1), salvage=True, max_vertices=10)
    assert result.salvage.candidates == (Candidate(8, 0), Candidate(124, 1, at_least=True))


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
    assert "more than 64" in report.search.verdict and report.search.working == 2  # decoded until two work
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

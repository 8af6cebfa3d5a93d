"""Hostile input: any bytes decode without an exception, within bounded memory, and say what was wrong.

A decode under tracemalloc must peak (``loads`` plus the anomaly list, texture
scans included) within a bound proportional to the input plus a constant (SPEC
§7: no allocation from an unchecked count; R12). Every arbitrary input, bit flip
and splice is traced; the truncation sweep, tens of thousands of decodes, traces
a fixed share (``traced_cut``) and checks the rest of its invariants on all.
"""

from __future__ import annotations

import os
import struct
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import avalint
from avalint.format import codes
from avalint.format.codec import layout as L
from avalint.format.model import Model
from avalint.format.pointer import locate

CORPUS = Path(__file__).resolve().parent.parent.parent / "corpus"
FILES = {
    f"{path.parent.name}/{path.stem}": path.read_bytes()
    for folder in ("valid", "invalid", "interop")
    for path in sorted((CORPUS / folder).glob("*.ava"))
}
DEEP_CHAIN = "valid/deep_bone_chain"
DECODER_CODES = set(codes.CODES)  # the codes the decoder may record
STOPS = tuple(sorted(codes.DECODE_STOPS))
# Measured peaks are about 25 bytes per input byte (a 49-byte bone record becomes a
# Bone with four arrays); an allocation sized from a bad count would be gigabytes.
MEMORY_PER_BYTE = 64
MEMORY_CONSTANT = 1 << 20
HOSTILE = settings(max_examples=100, deadline=None)


def decode(data: bytes, traced: bool = True) -> Model:
    """Decode and list the anomalies (under the memory bound when ``traced``), then check
    what holds for any input. Tracing slows decoding several times, so the long sweeps
    trace a deterministic share of their inputs and check everything else on all."""
    if traced:
        tracemalloc.start()
        try:
            model = avalint.loads(data)
            anomalies = model.anomalies
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak <= MEMORY_PER_BYTE * len(data) + MEMORY_CONSTANT, f"{peak} bytes for a {len(data)}-byte input"
    else:
        model = avalint.loads(data)
        anomalies = model.anomalies
    check_invariants(data, model, anomalies)
    return model


# Imports and caches filled by the first decode are not the input's fault.
_WARM = avalint.loads(FILES["valid/textured_cube"])
assert avalint.dumps(_WARM) == FILES["valid/textured_cube"] and _WARM.anomalies == []


def check_invariants(data: bytes, model: Model, anomalies) -> None:
    for anomaly in anomalies:
        assert anomaly.code in DECODER_CODES
        assert anomaly.pointer.startswith("/")
        if anomaly.offset is not None:
            assert 0 <= anomaly.offset <= len(data)
            if anomaly.length is not None:
                assert anomaly.length >= 0 and anomaly.offset + anomaly.length <= len(data)
    stops = [a for a in model.decoder_anomalies if a.code in STOPS]
    # Decoding stops once, with the anomaly saying why, exactly when the end id was not reached.
    assert len(stops) <= 1
    assert model.layout is not None  # a decoded model has its layout
    assert (len(stops) == 1) == (model.layout.end_id_offset is None)
    if not stops:
        assert avalint.dumps(model) == data  # decoded to the end: lossless, whatever it holds


# -- arbitrary bytes --------------------------------------------------------------------------


@HOSTILE
@given(st.binary(max_size=600))
@example(b"")
@example(b"B")
@example(b"B" + b"\xff" * 20)
def test_arbitrary_bytes(data):
    decode(data)


@HOSTILE
@given(st.binary(max_size=400))
def test_arbitrary_bytes_after_a_plausible_header(tail):
    """Past the header, so the counts, patches and bone records meet garbage."""
    decode(b"BAVA1" + struct.pack("<i", 1) + tail)


@HOSTILE
@given(st.lists(st.tuples(st.integers(0, 2), st.integers(-(2**31), 2**31 - 1)), max_size=30))
def test_a_bone_tree_of_arbitrary_records(records):
    """Bone records with any flags and counts, after an empty model (R13)."""
    body = b"".join(
        struct.pack("<ii", kind, kind) + b"n\0" + bytes(36) + struct.pack("<i", count % 5 if kind else count)
        for kind, count in records
    )
    decode(b"BAVA1" + struct.pack("<iii", 1, 0, 0) + bytes(4) + body + b"AVA1")


# -- every truncation of every corpus file ---------------------------------------------------------


def cuts(name: str, data: bytes, done: list[bytes]) -> range | list[int]:
    """The cut lengths of a file not already decoded as a prefix of an earlier file."""
    if name == DEEP_CHAIN:
        return deep_chain_cuts(data)
    shared = max((len(os.path.commonprefix([data, other])) for other in done), default=-1)
    return range(shared + 1, len(data))  # data[:cut] for cut <= shared was decoded for an earlier file


def deep_chain_cuts(data: bytes) -> list[int]:
    """Decoding a cut of the 2000-bone chain costs time in proportion to the bones before the cut,
    so it is cut everywhere before and inside its first 20 bones, everywhere in its last bone,
    and at 40 places in between (the records in between are alike)."""
    layout = avalint.loads(data).layout
    assert layout is not None
    first = layout.bones[20].offset
    last = layout.bones[-1].offset
    between = range(first, last, max(1, (last - first) // 40))
    return sorted({*range(first), *between, *range(last, len(data))})


def check_truncation(original: Model, full: bytes, cut: int, traced: bool) -> None:
    model = decode(full[:cut], traced)
    layout = original.layout
    assert layout is not None and layout.end_id_offset is not None and layout.reserved_offset is not None
    stops = [a for a in model.decoder_anomalies if a.code in STOPS]
    end = layout.end_id_offset + L.END_ID_SIZE
    if cut >= end:  # only trailing bytes were cut
        assert stops == [] and model.trailing == original.trailing[: cut - end]
        return
    bones = layout.reserved_offset + L.RESERVED_SIZE
    if original.bones and bones <= cut <= bones + L.END_ID_SIZE:
        # R13: at most 4 bytes after the reserved field read as an empty tree and its end id:
        # the decoder cannot know that bones were cut, so it names the end id.
        if cut < bones + L.END_ID_SIZE:
            assert [(a.code, a.pointer, a.offset) for a in stops] == [("AVA103", "/end_id", bones)]
            assert stops[0].details["missing"] == bones + L.END_ID_SIZE - cut
        else:
            assert stops == [] and model.bones == [] and model.effective_end_id == full[bones:cut]
            assert any(a.code == "AVA105" for a in model.anomalies) == (full[bones:cut] != original.header_id)
        return
    assert len(stops) == 1, (cut, model.decoder_anomalies)
    stop = stops[0]
    # It names the field that was cut: the same pointer locates that field in the whole file.
    assert locate(original, stop.pointer)[0] == stop.offset, (cut, stop)
    missing = stop.details["missing"]
    assert 0 < missing <= len(full) - cut
    if stop.code == "AVA103":
        assert stop.offset + stop.details["needed"] - cut == missing


def traced_cut(name: str, data: bytes, cut: int) -> bool:
    """Every cut of the valid files and interop vectors is traced, every 8th of the invalid
    ones (mostly the cube again) and of the deep chain's first bones, none deeper in it."""
    if name == DEEP_CHAIN:
        return cut % 8 == 0 and cut < 4096
    return not name.startswith("invalid/") or cut % 8 == 0


@pytest.mark.slow
def test_every_truncation_of_every_corpus_file():
    done: list[bytes] = []
    checked = traced = 0
    for name, data in FILES.items():
        whole = decode(data)
        complete = not any(a.code in STOPS for a in whole.decoder_anomalies)
        for cut in cuts(name, data, done):
            trace = traced_cut(name, data, cut)
            if complete:
                check_truncation(whole, data, cut, trace)
            else:
                decode(data[:cut], trace)
            checked += 1
            traced += trace
        done.append(data)
    assert checked > 40_000 and traced > 10_000


def test_the_truncation_sweep_covers_every_length_of_the_small_files():
    done: list[bytes] = []
    for name, data in FILES.items():
        covered = set(cuts(name, data, done))
        if name != DEEP_CHAIN:
            shared = max((len(os.path.commonprefix([data, other])) for other in done), default=-1)
            assert covered | set(range(min(shared + 1, len(data)))) == set(range(len(data)))
        done.append(data)


# -- bit flips and splices ----------------------------------------------------------------------------

FLIPPED = ("valid/textured_cube", "valid/skeleton", "valid/wide_textures", "interop/cube_textured",
           "invalid/AVA301_overrun_stream_packed")


@HOSTILE
@given(st.sampled_from(FLIPPED), st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 7)), min_size=1, max_size=4))
def test_random_bit_flips(name, flips):
    data = bytearray(FILES[name])
    for position, bit in flips:
        data[position % len(data)] ^= 1 << bit
    decode(bytes(data))


SPLICES = (struct.pack("<I", 0x7FFFFFFF), struct.pack("<I", 0x80000000), struct.pack("<i", -1))
SPLICED = ("valid/textured_cube", "valid/skeleton", "invalid/AVA301_overrun_stream_packed")


def count_fields(model: Model) -> dict[int, str]:
    """Offsets of the count and size fields, by pointer (SPEC §1)."""
    layout = model.layout
    assert layout is not None and layout.vertex_count_offset is not None and layout.patch_count_offset is not None
    fields = {layout.vertex_count_offset: "/vertices", layout.patch_count_offset: "/patches"}
    for index, offset in layout.texture_size_offsets.items():
        fields[offset] = f"/patches/{index}/texture/size"
    for index, bone in enumerate(layout.bones):
        fields[bone.count_offset] = f"/bones/{index}/vertices"
    return fields


@pytest.mark.slow
@pytest.mark.parametrize("name", SPLICED)
def test_splices_at_every_aligned_and_odd_offset(name):
    data = FILES[name]
    original = avalint.loads(data)
    counts = count_fields(original)
    flags = {bone.offset: f"/bones/{i}/progeny" for i, bone in enumerate(original.layout.bones)}
    flags.update({bone.offset + 4: f"/bones/{i}/sibling" for i, bone in enumerate(original.layout.bones)})
    widths = {
        int(original.layout.patch_offsets[i]) + 224: f"/patches/{i}/texture/width" for i in original.patches.textures
    }
    spliced_fields = 0
    for offset in range(len(data) - 3):
        if offset % 4 and not offset % 2:
            continue
        for value in SPLICES:
            model = decode(data[:offset] + value + data[offset + 4:])
            found = {(a.code, a.pointer, a.offset) for a in model.anomalies}
            signed = struct.unpack("<i", value)[0]
            if offset in counts and (signed < 0 or signed == 0x7FFFFFFF):
                # A count of -1, -2**31 or 2**31 - 1 cannot fit this file: AVA104 at that field.
                assert ("AVA104", counts[offset], offset) in found
                spliced_fields += 1
            elif offset in flags:
                assert ("AVA501", flags[offset], offset) in found  # R13: any non-zero reads as 1
                spliced_fields += 1
            elif offset in widths:
                assert {("AVA305", widths[offset], offset), ("AVA306", widths[offset], offset)} & found
                spliced_fields += 1
            elif offset == L.HEADER_SIZE - 4:
                assert ("AVA102", "/header/version", offset) in found
                spliced_fields += 1
    assert spliced_fields > 0

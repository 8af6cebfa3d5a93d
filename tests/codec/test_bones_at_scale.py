"""Bone-heavy files are read in one pass (issue 8, item 14): the work per bone is a few scalar reads.

The decoder used to build several small arrays for every bone record, and the
bone rules each rebuilt the table of every bone's vertices: 96 000 small bones
took 21.6 s. The test counts the array constructions, not the time.
"""

from __future__ import annotations

import struct
import tracemalloc

import numpy as np
import pytest

import avalint
from avalint.analysis.engine import check_bytes
from avalint.format import decode, samples
from avalint.format.model import Bone

COUNT = 5_000


def rigged_cube(count: int) -> bytes:
    """A cube with ``count`` bones in roots of ten; the first eight skin the cube (as benchmarks H2)."""
    model = samples.cube()
    bones = []
    for index in range(count):
        root = index - index % 10
        vertices = [index] if index < 8 else []
        bones.append(Bone(name=b"bone%d" % index, parent=None if index == root else root, vertices=vertices))
    model.bones = bones
    return avalint.dumps(model)


class Counting:
    """Wraps a numpy function and counts its calls."""

    def __init__(self, function) -> None:
        self.function, self.calls = function, 0

    def __call__(self, *args, **kwargs):
        self.calls += 1
        return self.function(*args, **kwargs)


@pytest.fixture
def counted(monkeypatch):
    counters = {}
    for name in ("frombuffer", "concatenate"):
        counters[name] = Counting(getattr(np, name))
        monkeypatch.setattr(np, name, counters[name])
    return counters


def test_decoding_many_bones_builds_no_array_per_bone(counted):
    data = rigged_cube(COUNT)
    model = decode.loads(data)
    assert len(model.bones) == COUNT and model.complete
    assert counted["frombuffer"].calls < 50, counted["frombuffer"].calls


def test_checking_many_bones_builds_the_bone_table_once(counted):
    data = rigged_cube(COUNT)
    assert check_bytes(data) == []
    # One for the bone table (AVA502–AVA505 and AVA206 share it), one elsewhere; it was one a bone rule.
    assert counted["concatenate"].calls <= 2, counted["concatenate"].calls


def test_the_quick_read_gives_what_the_record_says():
    data = rigged_cube(30)
    model = decode.loads(data)
    assert avalint.dumps(model) == data
    assert [b.name for b in model.bones[:3]] == [b"bone0", b"bone1", b"bone2"]
    assert [b.parent for b in model.bones[8:12]] == [0, 0, None, 10]
    assert [b.vertices.tolist() for b in model.bones[6:9]] == [[6], [7], []]
    assert all(b.translate.dtype == np.float32 and b.vertices.dtype == np.int32 for b in model.bones)


def test_a_bone_flag_other_than_one_is_still_reported_and_kept():
    data = bytearray(rigged_cube(3))
    first = data.rindex(b"bone0\0") - 8  # the progeny flag of bone 0
    struct.pack_into("<i", data, first, 7)
    model = decode.loads(bytes(data))
    assert [(a.code, a.pointer) for a in model.anomalies] == [("AVA501", "/bones/0/progeny")]
    assert model.bones[0].stored_flags == (7, 0) and avalint.dumps(model) == bytes(data)


def test_a_decoded_bone_has_every_field_a_constructed_one_has():
    decoded = decode.loads(rigged_cube(2)).bones[0]
    made = Bone(name=decoded.name, vertices=decoded.vertices)
    assert set(vars(decoded)) == set(vars(made))
    assert decoded == Bone(
        name=b"bone0", translate=decoded.translate, rotate=decoded.rotate, roll=decoded.roll,
        vertices=[0], stored_flags=(1, 0),
    )


def test_bone_vertex_lists_are_gathered_without_a_temporary_per_byte():
    """The decoder's working memory for the bones' vertex lists is a few bytes an entry (the
    offsets, one index each), not the 48 an entry of gathering every entry byte by byte: with a
    large model decoding, that working memory sits on top of the file and the model both."""
    count = 200_000
    model = avalint.format.model.Model(vertices=np.zeros((count, 3), np.float32))
    model.bones = samples.bones_covering(count, 64)
    data = avalint.dumps(model)
    tracemalloc.start()
    try:
        decoded = avalint.loads(data)
        current, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert sum(len(bone.vertices) for bone in decoded.bones) == count
    assert (peak - current) / count < 30

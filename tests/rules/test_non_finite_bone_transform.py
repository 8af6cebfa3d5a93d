"""AVA509 non-finite-bone-transform."""

import struct

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Bone, Model
from avalint.rules import non_finite_bone_transform as rule

FIELDS = ("translate", "rotate", "roll")


def found(data):
    return sorted((d.code, d.pointer) for d in check_bytes(data, Settings(frozenset({"AVA509"}))))


def rigged():
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 5, chain=True)
    return model


def test_finite_transforms_pass():
    model = rigged()
    big = np.finfo(np.float32).max
    model.bones[1].translate = np.array([big, -big, 0.0], np.float32)
    model.bones[2].rotate = np.array([np.finfo(np.float32).smallest_subnormal, -0.0, 1e-30], np.float32)
    assert found(dumps(model)) == []


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("axis", range(3))
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_each_component(field, axis, value):
    model = rigged()
    vector = getattr(model.bones[4], field).copy()
    vector[axis] = value
    setattr(model.bones[4], field, vector)
    assert found(dumps(model)) == [("AVA509", f"/bones/4/{field}")]


def test_one_finding_per_field_and_its_offset():
    model = rigged()
    model.bones[2].rotate = np.array([np.nan, np.inf, 0.0], np.float32)
    model.bones[2].roll = np.array([0.0, 0.0, -np.inf], np.float32)
    data = dumps(model)
    assert found(data) == [("AVA509", "/bones/2/roll"), ("AVA509", "/bones/2/rotate")]
    rotate = next(d for d in check_bytes(data, Settings(frozenset({"AVA509"}))) if d.pointer.endswith("rotate"))
    assert (rotate.offset, rotate.length) == (loads(data).layout.bones[2].transform_offset + 12, 12)


def test_nan_written_as_bytes():
    data = (
        b"BAVA1" + struct.pack("<iii", 1, 0, 0) + b"\0" * 4
        + struct.pack("<ii", 0, 0) + b"root\0"
        + struct.pack("<3f", 0.0, 0.0, 0.0) + bytes.fromhex("000000000000c0ff00000000")
        + struct.pack("<3fi", 0.0, 1.0, 0.0, 0) + b"AVA1"
    )
    assert found(data) == [("AVA509", "/bones/0/rotate")]


def test_a_bone_built_with_vectors_of_another_dtype():
    model = Model(bones=[Bone(name=b"a"), Bone(name=b"b", parent=0)])
    model.bones[1].translate = np.array([0.0, np.nan, 0.0])  # float64, assigned after construction
    assert [p.pointer for p in rule.check(Context(model))] == ["/bones/1/translate"]


def test_no_bones():
    assert found(dumps(samples.grid(1, 1))) == []


def test_a_deep_chain():
    model = samples.grid(2, 2)
    model.bones = samples.bones_covering(len(model.vertices), 20_000, chain=True)
    model.bones[-1].roll = np.array([np.nan, 0, 0], np.float32)
    assert found(dumps(model)) == [("AVA509", "/bones/19999/roll")]

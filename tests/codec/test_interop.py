"""The specification's examples (corpus/interop/): every decoded value against its JSON, bit for bit.

The JSON gives each f32 as the double it is exactly (e.g. 0.3333333432674408),
so a value is right only when widening the decoded float32 gives that double.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import avalint
from avalint.format.codec import layout as L

INTEROP = Path(__file__).resolve().parent.parent.parent / "corpus" / "interop"
NAMES = ("one_patch", "cube_textured", "skeleton")


def load_pair(name: str):
    data = (INTEROP / f"{name}.ava").read_bytes()
    return data, avalint.loads(data), json.loads((INTEROP / f"{name}.json").read_text())


def assert_f32_exact(decoded: np.ndarray, expected) -> None:
    """float32 values equal to JSON doubles exactly, and the JSON doubles are float32 values."""
    expected = np.asarray(expected, np.float64)
    assert decoded.dtype == np.float32
    assert decoded.shape == expected.shape
    assert np.array_equal(expected.astype(np.float32).astype(np.float64), expected)  # the vector is f32-exact
    assert decoded.astype(np.float64).tobytes() == expected.tobytes()


@pytest.mark.parametrize("name", NAMES)
def test_header(name):
    data, model, expected = load_pair(name)
    assert model.magic == b"B"
    assert model.header_id.hex() == expected["header_id_hex"]
    assert model.version == expected["version"]
    assert model.reserved.hex() == expected["reserved_hex"]
    assert model.effective_end_id == model.header_id
    assert model.trailing == b""
    assert model.anomalies == []
    assert model.complete


@pytest.mark.parametrize("name", NAMES)
def test_vertices(name):
    _, model, expected = load_pair(name)
    assert_f32_exact(model.vertices, expected["vertices"])


@pytest.mark.parametrize("name", NAMES)
def test_patches(name):
    _, model, expected = load_pair(name)
    assert len(model.patches) == len(expected["patches"])
    for patch, want in zip(model.patches, expected["patches"], strict=False):
        assert patch.corners.dtype == np.int32
        assert patch.corners.tolist() == want["corners"]
        # R6: the JSON names the controls; the array holds them in CONTROL_NAMES order.
        assert list(want["controls"]) == list(L.CONTROL_NAMES)
        assert_f32_exact(patch.controls, [want["controls"][n] for n in L.CONTROL_NAMES])
        # R7: likewise the attributes.
        assert list(want["attributes"]) == list(L.ATTRIBUTE_NAMES)
        assert_f32_exact(np.asarray(patch.attributes), [want["attributes"][n] for n in L.ATTRIBUTE_NAMES])
        for name_ in L.ATTRIBUTE_NAMES:
            assert patch.attribute(name_) == want["attributes"][name_]


@pytest.mark.parametrize("name", NAMES)
def test_textures(name):
    _, model, expected = load_pair(name)
    for patch, want in zip(model.patches, expected["patches"], strict=False):
        texture, want = patch.texture, want["texture"]
        if want is None:
            assert texture is None
            continue
        assert (texture.width, texture.height) == (want["width"], want["height"])
        assert len(texture.chunk) == want["rle_size"]
        pixels = texture.pixels
        assert pixels.shape == (want["height"], want["width"], 4) and pixels.dtype == np.uint8
        # R10: row 0 is the top row; each row is RGBA pixels left to right.
        assert [bytes(row).hex() for row in pixels] == want["pixels_rgba_rows_hex"]


def test_the_examples_cover_textures_and_bones():
    """So the other tests cannot pass vacuously."""
    assert sum(p["texture"] is not None for p in load_pair("cube_textured")[2]["patches"]) == 2
    assert max(p["texture"]["width"] for p in load_pair("cube_textured")[2]["patches"] if p["texture"]) > 128
    assert len(load_pair("skeleton")[2]["bones"]) == 4


@pytest.mark.parametrize("name", NAMES)
def test_bones(name):
    _, model, expected = load_pair(name)
    assert len(model.bones) == len(expected["bones"])
    for bone, want in zip(model.bones, expected["bones"], strict=False):
        assert bone.name == want["name"].encode("ascii")
        assert bone.parent == want["parent"]
        assert_f32_exact(bone.translate, want["translate"])
        assert_f32_exact(bone.rotate, want["rotate"])
        assert_f32_exact(bone.roll, want["roll"])
        assert bone.vertices.dtype == np.int32
        assert bone.vertices.tolist() == want["vertices"]


@pytest.mark.parametrize("name", NAMES)
def test_written_back_byte_for_byte(name):
    data, model, _ = load_pair(name)
    assert avalint.dumps(model) == data


@pytest.mark.parametrize("name", NAMES)
def test_the_model_round_trips(name):
    _, model, _ = load_pair(name)
    assert avalint.loads(avalint.dumps(model)) == model

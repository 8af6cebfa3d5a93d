"""The model's own operations (SPEC §6)."""

import numpy as np
import pytest

from avalint import samples
from avalint.model import Patches, Texture


def test_take_keeps_each_texture_on_its_patch_in_the_new_order():
    model = samples.with_textures(samples.grid(3, 1), {0: samples.gradient(2, 2), 2: samples.noise(3, 1)})
    taken = model.patches.take([2, 1, 0, 2])
    assert taken.corners.tolist() == model.patches.corners[[2, 1, 0, 2]].tolist()
    assert sorted(taken.textures) == [0, 2, 3]
    assert taken.textures[0] is model.patches.textures[2] and taken.textures[3] is model.patches.textures[2]
    assert taken.textures[2] is model.patches.textures[0]


def test_a_texture_needs_pixels_or_a_chunk_and_pixels_of_the_right_shape():
    with pytest.raises(ValueError):
        Texture(2, 2)
    with pytest.raises(ValueError):
        Texture.from_pixels(np.zeros((2, 2, 3), np.uint8))


def test_patch_arrays_must_agree():
    with pytest.raises(ValueError):
        Patches(np.zeros((2, 4), np.int32), np.zeros((3, 12, 3), np.float32))

"""The model's own operations (SPEC §6)."""

import numpy as np
import pytest

from avalint.format import samples
from avalint.format.model import Patches, Texture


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


def test_the_model_holds_data_and_never_reaches_back_into_the_decoder():
    """bytes -> decode -> model: decoding a texture and scanning it are the codec's (STYLE, data flows one way)."""
    import ast
    import subprocess
    import sys
    from pathlib import Path

    import avalint.format.model

    tree = ast.parse(Path(avalint.format.model.__file__).read_text(encoding="utf-8"))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    assert "avalint.format.decode" not in imported
    # A 1 x 1 texture with two bytes of slack after its last channel row (AVA304): its pixels and findings.
    code = (
        "import sys\n"
        "import avalint.format.model as m\n"
        "texture = m.Texture(1, 1, b'\\x00\\x01\\x00\\x02\\x00\\x03\\x00\\x04\\x00\\x05')\n"
        "model = m.Model([(0, 0, 0)] * 4, m.Patches([[0, 1, 2, 3]], textures={0: texture}))\n"
        "print(texture.pixels.tolist(), [a.code for a in model.anomalies],\n"
        "      'avalint.format.decode' in sys.modules)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.stdout.split() == ["[[[1,", "2,", "3,", "4]]]", "['AVA304']", "False"], result.stderr

"""AVA604 texture-not-power-of-two: off by default; a width or height that is not a power of two."""

from avalint import dumps
from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.model import Model, Texture
from tests.rules.rule_helpers import found

BASE = samples.grid(3, 1)


def textured(*sizes):
    return dumps(samples.with_textures(BASE, {i: samples.gradient(w, h) for i, (w, h) in enumerate(sizes)}))


def test_off_by_default():
    assert "AVA604" not in Settings.default().selected
    assert [d for d in check_bytes(textured((3, 5))) if d.code == "AVA604"] == []


def test_powers_of_two_pass_one_included():
    assert found(textured((1, 1), (2, 1024), (64, 8)), {"AVA604"}) == []


def test_a_side_that_is_not_a_power_of_two_names_the_texture():
    data = textured((16, 16), (24, 8), (3, 6))
    assert found(data, {"AVA604"}) == [("AVA604", "/patches/1/texture"), ("AVA604", "/patches/2/texture")]
    [both] = [d.message for d in check_bytes(data, Settings(frozenset({"AVA604"}))) if "patch 2" in d.message]
    assert "width 3" in both and "height 6" in both


def test_malformed_dimensions_are_left_to_ava305():
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(-3, 5, b"\0")
    assert found(dumps(Model(vertices=BASE.vertices, patches=patches)), {"AVA604"}) == []

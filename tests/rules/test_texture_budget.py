"""AVA603 texture-budget: a texture side over max-texture-side, all textures over max-total-texture-pixels."""

from avalint import dumps
from avalint.format import samples
from avalint.format.model import Model, Texture
from tests.rules.rule_helpers import found, message_through_the_command_line

BASE = samples.grid(3, 1)
TEXTURED = dumps(samples.with_textures(BASE, {0: samples.gradient(16, 4), 2: samples.gradient(4, 32)}))


def test_not_set_reports_nothing():
    assert found(TEXTURED, {"AVA603"}) == []


def test_a_side_over_the_budget_names_the_texture():
    assert found(TEXTURED, {"AVA603"}, max_texture_side=16) == [("AVA603", "/patches/2/texture")]
    assert found(TEXTURED, {"AVA603"}, max_texture_side=15) == [
        ("AVA603", "/patches/0/texture"), ("AVA603", "/patches/2/texture"),
    ]
    assert found(TEXTURED, {"AVA603"}, max_texture_side=32) == []


def test_the_total_is_one_finding_at_the_patches():
    # 16 x 4 + 4 x 32 = 192 pixels
    assert found(TEXTURED, {"AVA603"}, max_total_texture_pixels=191) == [("AVA603", "/patches")]
    assert found(TEXTURED, {"AVA603"}, max_total_texture_pixels=192) == []


def test_a_texture_too_large_to_decode_is_judged_by_its_dimensions_without_decoding():
    patches = BASE.patches.copy()
    patches.textures[1] = Texture(100_000, 100_000, b"\x80\x80")
    data = dumps(Model(vertices=BASE.vertices, patches=patches))
    assert set(found(data, {"AVA603"}, max_texture_side=4096, max_total_texture_pixels=10**9)) == {
        ("AVA603", "/patches/1/texture"), ("AVA603", "/patches"),
    }


def test_malformed_dimensions_are_not_judged():
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(-5000, 4, b"\0")
    data = dumps(Model(vertices=BASE.vertices, patches=patches))
    assert found(data, {"AVA603"}, max_texture_side=1, max_total_texture_pixels=0) == []


def test_the_messages_name_value_limit_and_file(tmp_path, monkeypatch):
    message = message_through_the_command_line(tmp_path, monkeypatch, TEXTURED, "max-texture-side = 20\n", "AVA603")
    assert "4 x 32" in message and "20" in message and "max-texture-side" in message and "avalint.toml" in message
    message = message_through_the_command_line(
        tmp_path, monkeypatch, TEXTURED, "max-total-texture-pixels = 100\n", "AVA603"
    )
    assert "192 pixels" in message and "100" in message and "max-total-texture-pixels" in message

"""AVA306 texture-too-large: width × height over max-texture-pixels; the chunk is not decoded."""

import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes, check_model
from avalint.analysis.rule import Context, Options
from avalint.format import samples
from avalint.format.model import Model, Texture
from avalint.rules import texture_too_large

BASE = samples.grid(2, 1)
PATCH0 = 9 + 4 + 12 * len(BASE.vertices) + 4
TEXTURED = samples.with_textures(BASE, {0: samples.gradient(4, 4), 1: samples.gradient(2, 3)})
VALID = dumps(TEXTURED)


def settings(codes=("AVA306",), limit=16_777_216):
    return Settings(frozenset(codes), options=Options(max_texture_pixels=limit))


def found(data, codes=("AVA306",), limit=16_777_216):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, settings(codes, limit))]


def test_the_default_limit_is_documented_and_used():
    assert texture_too_large.RULE.option_defaults() == {"max-texture-pixels": Options().max_texture_pixels}


@pytest.mark.parametrize("limit", [15, 1, 6])
def test_a_texture_over_the_limit_fires(limit):
    assert found(VALID, limit=limit)[0] == ("AVA306", "/patches/0/texture/width", PATCH0 + 224, 8)


def test_the_limit_itself_is_allowed():
    assert found(VALID, limit=16) == []
    assert found(VALID, limit=12) == [("AVA306", "/patches/0/texture/width", PATCH0 + 224, 8)]
    assert found(VALID) == []


def test_a_huge_texture_with_a_small_chunk_is_reported_without_decoding():
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(100_000, 100_000, b"\x80\x80")
    data = dumps(Model(vertices=BASE.vertices, patches=patches))
    rle_codes = ("AVA301", "AVA302", "AVA303", "AVA304", "AVA306", "AVA307")
    assert found(data, rle_codes) == [("AVA306", "/patches/0/texture/width", PATCH0 + 224, 8)]
    assert not loads(data).patches.textures[0].decodable


def test_the_rle_rules_leave_a_skipped_texture_alone():
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(4, 4, b"\x80")  # would be a no-op and truncated, if decoded
    data = dumps(Model(vertices=BASE.vertices, patches=patches))
    rle_codes = ("AVA302", "AVA303", "AVA306")
    assert [code for code, *_ in found(data, rle_codes, limit=15)] == ["AVA306"]
    assert [code for code, *_ in found(data, rle_codes, limit=16)] == ["AVA302", "AVA303"]


def test_a_model_decoded_with_a_higher_limit_is_held_to_the_limit_in_force():
    model = loads(VALID)  # decoded with the default limit
    diagnostics = check_model(model, settings(limit=10))
    assert [(d.code, d.pointer, d.offset, d.length) for d in diagnostics] == [
        ("AVA306", "/patches/0/texture/width", PATCH0 + 224, 8),
    ]
    # Decoded with the same limit: one finding, not two.
    assert len(check_model(loads(VALID, max_texture_pixels=10), settings(limit=10))) == 1


def test_no_fix_is_offered():
    assert texture_too_large.RULE.fix_applicability is None and not hasattr(texture_too_large, "fix")
    problems = list(texture_too_large.check(Context(loads(VALID, max_texture_pixels=4), Options(max_texture_pixels=4))))
    assert len(problems) == 2 and not any(p.fixable for p in problems)

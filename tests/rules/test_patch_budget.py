"""AVA602 patch-budget: more patches than max-patches; the declared count, once it decoded."""

from avalint import dumps
from avalint.format import samples
from tests.rules.rule_helpers import found, message_through_the_command_line

CUBE = samples.cube()  # 6 patches
DATA = dumps(CUBE)
PATCHES = 9 + 4 + 12 * len(CUBE.vertices)  # the patch count


def test_not_set_reports_nothing():
    assert found(DATA, {"AVA602"}) == []


def test_over_and_at_the_budget():
    assert found(DATA, {"AVA602"}, max_patches=5) == [("AVA602", "/patches")]
    assert found(DATA, {"AVA602"}, max_patches=6) == []


def test_a_file_cut_inside_its_patches_is_judged_by_the_declared_count():
    textured = dumps(samples.with_textures(CUBE, {5: samples.gradient(8, 8)}))
    cut = textured[: len(textured) - 40]  # inside the texture of patch 5: the count (6) had decoded
    assert ("AVA602", "/patches") in found(cut, {"AVA103", "AVA104", "AVA602"}, max_patches=5)


def test_a_count_rejected_as_ava104_is_not_judged():
    cut = DATA[: PATCHES + 4 + 232]  # room for one record of six
    assert found(cut, {"AVA104", "AVA602"}, max_patches=0) == [("AVA104", "/patches")]


def test_the_message_names_value_limit_and_file(tmp_path, monkeypatch):
    message = message_through_the_command_line(tmp_path, monkeypatch, DATA, "max-patches = 2\n", "AVA602")
    assert "6 patches" in message and "2" in message and "max-patches" in message and "avalint.toml" in message

"""AVA605 bone-budget: more bones than max-bones, a tree deeper than max-bone-depth (a root is at depth 1)."""

from avalint import dumps
from avalint.format import samples
from avalint.format.model import Bone
from tests.rules.rule_helpers import found, message_through_the_command_line

CUBE = samples.cube()


def rigged(bones):
    model = samples.cube()
    model.bones = bones
    return dumps(model)


CHAIN = rigged(samples.bones_covering(len(CUBE.vertices), 5, chain=True))  # depths 1 … 5
TREE = rigged([  # root (1), arm (2), hand (3), leg (2)
    Bone(b"root", None, (0, 0, 0), (0, 0, 0), (0, 1, 0), [0, 1]),
    Bone(b"arm", 0, (0, 0, 0), (0, 0, 0), (0, 1, 0), [2, 3]),
    Bone(b"hand", 1, (0, 0, 0), (0, 0, 0), (0, 1, 0), [4, 5]),
    Bone(b"leg", 0, (0, 0, 0), (0, 0, 0), (0, 1, 0), [6, 7]),
])


def test_not_set_reports_nothing():
    assert found(CHAIN, {"AVA605"}) == []


def test_the_count():
    assert found(TREE, {"AVA605"}, max_bones=3) == [("AVA605", "/bones")]
    assert found(TREE, {"AVA605"}, max_bones=4) == []


def test_a_root_is_at_depth_one_and_the_first_deepest_bone_is_named():
    assert found(TREE, {"AVA605"}, max_bone_depth=3) == []
    assert found(TREE, {"AVA605"}, max_bone_depth=2) == [("AVA605", "/bones/2")]
    assert found(CHAIN, {"AVA605"}, max_bone_depth=4) == [("AVA605", "/bones/4")]
    assert found(CHAIN, {"AVA605"}, max_bone_depth=5) == []
    assert found(dumps(CUBE), {"AVA605"}, max_bone_depth=1, max_bones=0) == []


def test_a_deep_chain_is_walked_without_recursion():
    deep = rigged(samples.bones_covering(len(CUBE.vertices), 5000, chain=True))
    assert found(deep, {"AVA605"}, max_bone_depth=4999) == [("AVA605", "/bones/4999")]


def test_a_cut_tree_is_a_lower_bound(tmp_path, monkeypatch):
    cut = CHAIN[:-30]  # inside the last bone
    assert ("AVA605", "/bones/3") in found(cut, {"AVA103", "AVA104", "AVA605"}, max_bone_depth=3)
    assert found(cut, {"AVA605"}, max_bone_depth=5) == []  # what was read does not exceed it
    message = message_through_the_command_line(tmp_path, monkeypatch, cut, "max-bones = 2\n", "AVA605")
    assert "at least" in message and "max-bones" in message and "avalint.toml" in message


def test_the_message_names_value_limit_and_file(tmp_path, monkeypatch):
    message = message_through_the_command_line(tmp_path, monkeypatch, TREE, "max-bone-depth = 2\n", "AVA605")
    assert "3 levels" in message and "bone 2" in message and "max-bone-depth" in message and "avalint.toml" in message

"""A safe fix keeps the bones' content (SPEC §2): names, parents, transforms bit for bit, and each
bone's set of vertices (their order and repetition are not content).

``content_difference`` compares all bones at once; what it says must be what comparing them one by
one says: the first bone that changed, and what changed in it.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from avalint.format import samples
from avalint.format.model import Bone
from avalint.repair.fixer import content_difference


def one_by_one(a: list[Bone], b: list[Bone]) -> str | None:
    """The words of the first bone that differs, compared bone by bone."""
    for index, (x, y) in enumerate(zip(a, b, strict=True)):
        if x.name != y.name or x.parent != y.parent:
            return f"/bones/{index}: name or parent changed"
        for part in ("translate", "rotate", "roll"):
            if getattr(x, part).tobytes() != getattr(y, part).tobytes():
                return f"/bones/{index}/{part} changed"
        if set(x.vertices.tolist()) != set(y.vertices.tolist()):
            return f"/bones/{index}/vertices: the set of vertices changed"
    return None


FLOATS = st.sampled_from([0.0, -0.0, 1.0, 0.5, float("nan"), float("inf")])
VERTEX_LISTS = st.lists(st.integers(-3, 12), max_size=5)


@st.composite
def bones(draw) -> list[Bone]:
    count = draw(st.integers(1, 6))
    return [
        Bone(
            f"b{index}".encode(),
            None if index == 0 else draw(st.integers(0, index - 1)),
            [draw(FLOATS) for _ in range(3)],
            [draw(FLOATS) for _ in range(3)],
            [draw(FLOATS) for _ in range(3)],
            draw(VERTEX_LISTS),
        )
        for index in range(count)
    ]


@st.composite
def changed(draw, bones: list[Bone]) -> list[Bone]:
    """A copy of ``bones`` with up to three edits, some of content and some not (order, repetition)."""
    out = [Bone(b.name, b.parent, b.translate.copy(), b.rotate.copy(), b.roll.copy(), b.vertices.copy())
           for b in bones]
    for _ in range(draw(st.integers(0, 3))):
        bone = out[draw(st.integers(0, len(out) - 1))]
        edit = draw(st.sampled_from(["name", "parent", "translate", "rotate", "roll", "add", "repeat", "reverse"]))
        if edit == "name":
            bone.name += b"x"
        elif edit == "parent":
            bone.parent = None if bone.parent else 0
        elif edit in ("translate", "rotate", "roll"):
            getattr(bone, edit)[draw(st.integers(0, 2))] = draw(FLOATS)
        elif edit == "add":
            bone.vertices = np.append(bone.vertices, np.int32(draw(st.integers(-3, 12))))
        elif edit == "repeat":
            bone.vertices = np.concatenate([bone.vertices, bone.vertices[:1]])
        else:
            bone.vertices = bone.vertices[::-1].copy()
    return out


def with_bones(bones: list[Bone]):
    model = samples.cube()
    model.bones = bones
    return model


@settings(max_examples=150)
@given(st.data())
def test_the_bones_compared_at_once_say_what_one_by_one_says(data):
    before = data.draw(bones())
    after = data.draw(changed(before))
    assert content_difference(with_bones(before), with_bones(after)) == one_by_one(before, after)


def test_a_bone_whose_arrays_are_not_as_decoded_is_compared_too():
    before = [Bone(b"a", None, (1, 2, 3), vertices=[1, 2])]
    after = [Bone(b"a", None, (1, 2, 3), vertices=[2, 1])]
    after[0].vertices = after[0].vertices.astype(np.int64)  # set by hand: not int32
    assert content_difference(with_bones(before), with_bones(after)) is None
    after[0].vertices = np.array([1, 3], np.int64)
    assert content_difference(with_bones(before), with_bones(after)) == "/bones/0/vertices: the set of vertices changed"

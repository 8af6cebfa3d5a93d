"""AVA509 non-finite-bone-transform

What it checks
    A bone's translate, rotate and roll handle vectors (R13) hold finite
    numbers: no NaN, +Inf or -Inf in any of their x, y, z components.

Why it matters
    A bone's transform is composed into every descendant's: one NaN moves the
    whole sub-tree, and every vertex it owns, to NaN, and the model vanishes
    when animated.

Example
    Bone 4 whose rotate is ``(0.0, nan, 0.0)`` is reported at
    ``/bones/4/rotate``.

Fix
    None: there is no value to recover. Set the transform in the modelling
    tool and export again.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.format.model import Bone

RULE = Rule(
    code="AVA509",
    name="non-finite-bone-transform",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="NaN or ±Inf in a bone's translate, rotate or roll handle",
)

TRANSFORM_FIELDS = ("translate", "rotate", "roll")


def _transforms(bones: list[Bone]) -> np.ndarray:
    """(B, 3, 3) float32: bone, field, axis; one cheap pass over the bones, then whole-array tests."""
    raw = b"".join(bone.translate.tobytes() + bone.rotate.tobytes() + bone.roll.tobytes() for bone in bones)
    if len(raw) == 36 * len(bones):
        return np.frombuffer(raw, np.float32).reshape(-1, 3, 3)
    # A bone built in code may hold vectors of another dtype; convert them one by one.
    return np.array([(bone.translate, bone.rotate, bone.roll) for bone in bones], np.float32)


def check(ctx: Context) -> Iterator[Problem]:
    bones = ctx.model.bones
    if not bones:
        return
    transforms = _transforms(bones)
    bad_bones, bad_fields = np.nonzero(~np.isfinite(transforms).all(axis=2))
    for index, field in zip(bad_bones.tolist(), bad_fields.tolist(), strict=False):
        name = TRANSFORM_FIELDS[field]
        values = ", ".join(repr(float(v)) for v in transforms[index, field])
        yield Problem(
            f"/bones/{index}/{name}",
            f"the {name} of bone {index} is ({values}); bone transforms must be finite numbers: "
            "set it in the modelling tool and export again",
            data={"bone": index, "field": name},
        )

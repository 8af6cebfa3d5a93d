"""AVA501 bone-flag-value

What it checks
    The progeny and sibling flags of every bone record are exactly 0 or 1
    (R13). Any non-zero value is read as 1, so the tree decodes the same, but
    the file is not in canonical form (R14).

Why it matters
    Readers that test ``flag == 1`` instead of ``flag != 0`` lose every bone
    after the first odd flag: the tree ends early, or the reader walks into the
    vertex data as if it were a bone record.

Example
    Bone 4 whose progeny flag is stored as 2 is reported at
    ``/bones/4/progeny``; a sibling flag of -1 at ``/bones/4/sibling``.

Fix
    Safe: the flag is written as 1, the value every reader agrees with. The
    bone tree is unchanged.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.format import codes
from avalint.format.model import Model

RULE = Rule.decoded(
    codes.BONE_FLAG_VALUE,
    fix_applicability=Applicability.SAFE,
    summary="a progeny or sibling flag other than 0 or 1",
    fix_summary="write the flag as 1",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(ctx, "AVA501", advice="run `avalint fix` to write 1")


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    # Without stored flags the encoder writes 0/1 from the tree, which a decoded
    # model's stored flags agree with (non-zero exactly where a child or sibling follows).
    indices = {problem.data["bone"] for problem in problems}
    bones = [replace(bone, stored_flags=None) if i in indices else bone for i, bone in enumerate(model.bones)]
    return edit.rebuilt(model, bones=bones)

"""AVA506 bone-name-empty

What it checks
    Every bone has a name: the name field is more than its NUL terminator (R13).

Why it matters
    Rigs, animation clips and scripts address bones by name. A bone without one
    cannot be animated from outside the file, and tools that key bones by name
    merge all the unnamed ones into a single bone.

Example
    Bone 4 whose record starts ``00000000 00000000 00 …`` (flags, then an
    immediate NUL) is reported at ``/bones/4/name``.

Fix
    None: only the author knows what the bone is. Name it in the modelling
    tool.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural

RULE = Rule(
    code="AVA506",
    name="bone-name-empty",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="a bone's name is empty",
)


def check(ctx: Context) -> Iterator[Problem]:
    bones = ctx.model.bones
    for index in [i for i, bone in enumerate(bones) if not bone.name]:
        parent = bones[index].parent
        where = "a root" if parent is None else f"a child of bone {parent}"
        offset, length = ctx.facts.bone_name_span(index)
        yield Problem(
            f"/bones/{index}/name",
            f"bone {index} ({where}, {plural(len(bones[index].vertices), 'vertex', 'vertices')}) has an empty name; "
            "give it a unique name",
            offset,
            length,
            data={"bone": index},
        )

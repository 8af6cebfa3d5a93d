"""AVA507 bone-name-duplicate

What it checks
    No two bones share a name (R13). Names are compared as the raw bytes the
    file stores; empty names are AVA506's and are not compared.

Why it matters
    Tools look bones up by name: an animation clip meant for one of two
    "forearm" bones drives whichever the importer finds first, and the other
    never moves.

Example
    Bones 2 and 9 both named ``forearm``: bone 9 is reported at
    ``/bones/9/name``, quoting bone 2.

Fix
    None: only the author knows which bone is which. Rename one of them.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import quoted_name

RULE = Rule(
    code="AVA507",
    name="bone-name-duplicate",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="two bones share a name",
)


def check(ctx: Context) -> Iterator[Problem]:
    first: dict[bytes, int] = {}
    repeats: list[tuple[int, int]] = []
    for index, bone in enumerate(ctx.model.bones):
        if not bone.name:
            continue
        earlier = first.setdefault(bone.name, index)
        if earlier != index:
            repeats.append((index, earlier))
    for index, earlier in repeats:
        offset, length = ctx.facts.bone_name_span(index)
        yield Problem(
            f"/bones/{index}/name",
            f"bone {index} is named {quoted_name(ctx.model.bones[index].name)}, like bone {earlier}; "
            "rename one of them so each bone can be found by name",
            offset,
            length,
            data={"bone": index, "first": earlier},
        )

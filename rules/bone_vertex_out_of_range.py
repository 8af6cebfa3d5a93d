"""AVA502 bone-vertex-out-of-range

What it checks
    Every vertex index a bone lists (R13) names a vertex of the file: it is at
    least 0 and less than the vertex count.

Why it matters
    A skinning tool that follows the index reads past the vertex list: it
    crashes, or moves memory that is not a vertex. The index usually survives
    from before vertices were deleted, so the bone also lost a vertex it meant.

Example
    In a file with 800 vertices, bone 4 listing vertex 913 first is reported at
    ``/bones/4/vertices/0``.

Fix
    Unsafe: the index is removed from the bone's list. The bone then owns fewer
    vertices than its author meant; reassign them in the modelling tool if it
    matters.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.core.wording import plural
from avalint.format.model import Model

RULE = Rule(
    code="AVA502",
    name="bone-vertex-out-of-range",
    severity=Severity.ERROR,
    fix_applicability=Applicability.UNSAFE,
    summary="a bone vertex index < 0 or ≥ the vertex count",
    fix_summary="drop the index from the bone",
    renumbering=5,
)


def check(ctx: Context) -> Iterator[Problem]:
    model = ctx.model
    table = ctx.facts.bone_vertices
    if not len(table.vertex):
        return  # no bone lists a vertex (a model without bones)
    count = len(model.vertices)
    for row in (~table.valid).nonzero()[0].tolist():
        bone, position, vertex = int(table.bone[row]), int(table.position[row]), int(table.vertex[row])
        reason = "an index cannot be negative" if vertex < 0 else f"the file has {plural(count, 'vertex', 'vertices')}"
        yield Problem(
            f"/bones/{bone}/vertices/{position}",
            f"entry {position} of {ctx.facts.bone_label(bone)} is vertex {vertex}, but {reason}; "
            "remove the index or assign the vertex it meant",
            data={"bone": bone, "positions": [position], "vertex": vertex},
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.without_positions(model, problems)

"""AVA503 bone-vertex-duplicate

What it checks
    No bone lists the same vertex twice (R13). Only indices that name a vertex
    of the file count; an index out of range is AVA502's.

Why it matters
    Tools that weight a vertex by how often its bone lists it move it twice as
    far; others count the bone's vertices wrong. Either way the duplicate says
    nothing the first listing did not.

Example
    Bone 4 listing ``[3, 8, 3]`` is reported at ``/bones/4/vertices/2``, the
    second listing of vertex 3, quoting the first at entry 0.

Fix
    Safe: the first listing is kept and later ones are removed. The set of
    vertices every bone owns is unchanged.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.model import Model

RULE = Rule(
    code="AVA503",
    name="bone-vertex-duplicate",
    severity=Severity.WARNING,
    fix_applicability=Applicability.SAFE,
    summary="a bone lists the same vertex twice",
    fix_summary="keep the first listing of the vertex and drop the others",
    marks="vertex",
)


def check(ctx: Context) -> Iterator[Problem]:
    if not ctx.facts.bone_vertex_repeated:
        return  # the common case: every listed vertex is listed once
    table = ctx.facts.bone_vertices
    rows = table.valid.nonzero()[0]
    rows = rows[np.lexsort((table.position[rows], table.vertex[rows], table.bone[rows]))]
    bone, vertex = table.bone[rows], table.vertex[rows]
    repeat = np.zeros(len(rows), bool)
    repeat[1:] = (bone[1:] == bone[:-1]) & (vertex[1:] == vertex[:-1])
    if not repeat.any():
        return
    # The first listing of each (bone, vertex) run in the sorted order is its earliest position.
    run_start = np.maximum.accumulate(np.where(repeat, 0, np.arange(len(rows))))
    first_position = table.position[rows[run_start]]
    for k in repeat.nonzero()[0].tolist():
        owner, listed = int(bone[k]), int(vertex[k])
        position, first = int(table.position[rows[k]]), int(first_position[k])
        yield Problem(
            f"/bones/{owner}/vertices/{position}",
            f"{ctx.facts.bone_label(owner)} lists vertex {listed} again at entry {position}, "
            f"after entry {first}; list each vertex once",
            data={"bone": owner, "positions": [position], "vertex": listed, "first": first},
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.without_positions(model, problems)

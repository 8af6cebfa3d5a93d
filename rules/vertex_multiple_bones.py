"""AVA504 vertex-multiple-bones

What it checks
    No vertex is listed by more than one bone (R13): each vertex belongs to
    one bone, the first in file order that lists it. Only indices that name a
    vertex of the file count; an index out of range is AVA502's.

Why it matters
    The format has no weights: a vertex listed by two bones is moved by
    whichever one the importer happens to apply last, so the same file animates
    differently in different tools.

Example
    Vertex 17 listed by bone 2 and again by bone 5 (at its entry 3) is
    reported at ``/bones/5/vertices/3``, quoting bone 2.

Fix
    Unsafe: the first bone in file order keeps the vertex; it is removed from
    every later bone's list. This changes which bone moves the vertex if the
    author meant a later one.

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
    code="AVA504",
    name="vertex-multiple-bones",
    severity=Severity.WARNING,
    fix_applicability=Applicability.UNSAFE,
    summary="a vertex is listed by more than one bone",
    fix_summary="keep the first bone's claim and drop the vertex from later bones",
    renumbering=6,
    marks="vertex",
)


def check(ctx: Context) -> Iterator[Problem]:
    if not ctx.facts.bone_vertex_repeated:
        return  # the common case: every listed vertex is listed once
    table = ctx.facts.bone_vertices
    rows = table.valid.nonzero()[0]
    # Sorted by vertex, then bone (file order), then position: each vertex's first row is its first claim.
    rows = rows[np.lexsort((table.position[rows], table.bone[rows], table.vertex[rows]))]
    bone, vertex = table.bone[rows], table.vertex[rows]
    index = np.arange(len(rows))
    vertex_start = np.ones(len(rows), bool)
    vertex_start[1:] = vertex[1:] != vertex[:-1]
    first_bone = bone[np.maximum.accumulate(np.where(vertex_start, index, 0))]
    later = bone != first_bone
    if not later.any():
        return
    claim_start = vertex_start.copy()
    claim_start[1:] |= bone[1:] != bone[:-1]
    later_rows = later.nonzero()[0]
    claims = np.split(later_rows, claim_start[later_rows].nonzero()[0][1:])
    for claim in claims:
        k = int(claim[0])
        owner, listed, keeper = int(bone[k]), int(vertex[k]), int(first_bone[k])
        positions = table.position[rows[claim]].tolist()
        yield Problem(
            f"/bones/{owner}/vertices/{positions[0]}",
            f"vertex {listed} is listed by {ctx.facts.bone_label(owner)} at entry {positions[0]}, but already by "
            f"{ctx.facts.bone_label(keeper)}; a vertex belongs to one bone, so list it only in the one that moves it",
            data={"bone": owner, "positions": positions, "vertex": listed, "first_bone": keeper},
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.without_positions(model, problems)

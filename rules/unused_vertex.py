"""AVA205 unused-vertex

What it checks
    Every vertex is a corner of some patch. A vertex that only bones list
    still counts as unused: bones deform geometry, they are not geometry.

    On a file whose decoding stopped early (AVA103, AVA104) this rule does not
    run: what it looks for may stand in the part that was not read.

Why it matters
    Unused vertices bloat the file, skew its bounding box (and so every
    relative tolerance), and are usually left over from deleted faces.

Example
    ``vertex 12 at (1, 2, 0) is not a corner of any patch``.

Fix
    Unsafe: the vertex is removed and every later vertex moves down; every
    patch corner and bone vertex index is renumbered to match. A bone index
    naming a removed vertex is dropped from that bone. Out-of-range indices
    (AVA201, AVA502) are left as they are.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from avalint.analysis import edit
from avalint.analysis.facts import vertex_offsets
from avalint.analysis.rule import Context, Crowd, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.codec.layout import VERTEX_SIZE
from avalint.format.model import Model

RULE = Rule(
    code="AVA205",
    name="unused-vertex",
    severity=Severity.WARNING,
    fix_applicability=Applicability.UNSAFE,
    summary="a vertex no patch corner uses",
    fix_summary="remove the vertex and renumber every index",
    needs_whole_file=True,
    renumbering=4,
    marks="vertex",
)


def check(ctx: Context) -> Iterator[Crowd]:
    if ctx.facts.all_vertices_used:
        return  # the common case
    unused = (~ctx.facts.vertex_used).nonzero()[0]
    # One crowd: a file can have millions of unused vertices, and a held finding is then a row.
    yield Crowd(len(unused), partial(_explain, unused, ctx.model.vertices), vertex_offsets(ctx.model, unused),
                VERTEX_SIZE)


def _explain(unused: np.ndarray, vertices: np.ndarray, row: int) -> Problem:
    vertex = int(unused[row])
    x, y, z = vertices[vertex].tolist()  # float32 as Python floats (a signalling NaN becomes a quiet one)
    return Problem(
        f"/vertices/{vertex}",
        f"vertex {vertex} at ({x:.9g}, {y:.9g}, {z:.9g}) is not a corner of any patch; "
        "remove it (unsafe fix) or use it",
        data={"vertex": vertex},
    )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    remove = np.zeros(len(model.vertices), bool)
    remove[[p.data["vertex"] for p in problems]] = True
    return edit.remove_vertices(model, remove)

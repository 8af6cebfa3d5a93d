"""AVA206 coincident-vertices

What it checks
    No two distinct vertices are at the same position within
    ``coincident-tolerance`` times the diagonal of the bounding box of the
    finite vertices (Euclidean distance). Each vertex that has a lower-indexed
    vertex within tolerance is reported once, naming the lowest such vertex.
    Vertices with a NaN or infinite coordinate (AVA202) never coincide. When the
    diagonal is 0 the tolerance is 0: only exactly equal positions coincide.

Why it matters
    Coincident but distinct vertices split a surface that looks closed: the
    patches around them share no edge, so the model has invisible seams,
    shading breaks and cracks under deformation.

Example
    ``vertex 40 at (1, 0, 0) is at the same position as vertex 3 (tolerance 1.41e-06)``, or
    ``vertex 41 at (0, 1e-07, 0) is at distance 1e-07 from vertex 0 at (0, 0, 0) (tolerance 1.41e-06)``.

Fix
    Unsafe: each reported vertex is welded into the lowest-indexed vertex within
    tolerance of it (following chains to the lowest): every patch corner and
    bone vertex index naming it is replaced. The welded vertex itself stays in
    the list, now unused, for AVA205 to remove in a later round. A bone may then
    list a vertex twice (AVA503). A vertex that no corner or bone names (already
    unused, AVA205) is still reported, without a fix: there is nothing to weld.

Options
    - `coincident-tolerance` (default: 1e-06): largest distance, as a fraction of the bounding-box diagonal, at which two vertices are at the same position.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from avalint.analysis import edit
from avalint.analysis.facts import format_number, vertex_offsets
from avalint.analysis.rule import Context, Crowd, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.codec.layout import VERTEX_SIZE
from avalint.format.model import Model

RULE = Rule(
    code="AVA206",
    name="coincident-vertices",
    severity=Severity.INFO,
    fix_applicability=Applicability.UNSAFE,
    summary="distinct vertices at the same position within tolerance",
    fix_summary="weld each vertex into the lowest-indexed one at its position",
    options=("coincident-tolerance",),
    renumbering=2,
    marks="vertex",
)


def check(ctx: Context) -> Iterator[Crowd]:
    facts = ctx.facts
    lowest = facts.coincident_with
    coincident = (lowest < np.arange(len(lowest))).nonzero()[0]
    if not len(coincident):
        return  # what refers to the vertices matters only to a finding
    weldable = facts.vertex_referenced[coincident]
    explain = partial(_explain, coincident, lowest[coincident], weldable, ctx.model.vertices,
                      format_number(facts.coincident_tolerance))
    # One crowd: millions of vertices may coincide, and a held finding is then a row.
    yield Crowd(len(coincident), explain, vertex_offsets(ctx.model, coincident), VERTEX_SIZE, weldable)


def _explain(coincident: np.ndarray, into: np.ndarray, weldable: np.ndarray, vertices: np.ndarray, tolerance: str,
             row: int) -> Problem:
    """The finding of row ``row``; the message's numbers are ``format_number``'s ``.9g``."""
    vertex, other = int(coincident[row]), int(into[row])
    (x, y, z), (a, b, c) = vertices[vertex].tolist(), vertices[other].tolist()  # float32 as Python floats
    distance = 0.0 if (x, y, z) == (a, b, c) else _distance(np.array([[x, y, z]]), np.array([[a, b, c]]))
    where = (
        f"is at the same position as vertex {other}"
        if distance == 0
        else f"is at distance {distance:.9g} from vertex {other} at ({a:.9g}, {b:.9g}, {c:.9g})"
    )
    # Nothing names a vertex no corner or bone uses: welding it would change nothing (AVA205 removes it).
    advice = "weld them (unsafe fix) or move one" if weldable[row] else "nothing refers to it, so there is nothing to weld"
    return Problem(
        f"/vertices/{vertex}",
        f"vertex {vertex} at ({x:.9g}, {y:.9g}, {z:.9g}) {where} (tolerance {tolerance}); {advice}",
        data={"vertex": vertex, "into": other},
    )


def _distance(points: np.ndarray, targets: np.ndarray) -> float:
    """The Euclidean distance, as one row of a vectorized computation gives it (the message's digits)."""
    return float(np.sqrt(((points - targets) ** 2).sum(axis=1))[0])


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    into = np.arange(len(model.vertices), dtype=np.int64)
    into[[p.data["vertex"] for p in problems]] = [p.data["into"] for p in problems]
    return edit.weld_vertices(model, edit.resolve_chains(into))

"""AVA203 degenerate-patch

What it checks
    The four corners of each patch are four distinct vertex indices (R5).

Why it matters
    A patch whose corners repeat a vertex collapses an edge to a point (a quad
    folded into a triangle) or folds onto itself; tangents and normals are
    undefined along the collapsed edge and many tools reject or mis-shade it.

Example
    ``patch 7 has corners [3, 4, 4, 9]: vertex 4 is corner 1 and corner 2``.

Fix
    None: whether the patch should be a triangle, be split, or go is a modelling
    decision. In edge analysis (AVA211–AVA214) an edge from a vertex to itself is
    skipped, and a patch that would use the same vertex pair as two of its edges
    is left out, so a degenerate patch causes no further findings.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity

RULE = Rule(
    code="AVA203",
    name="degenerate-patch",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="a patch's four corners are not four distinct vertices",
)


def check(ctx: Context) -> Iterator[Problem]:
    if ctx.facts.all_patches_distinct:
        return  # the common case
    corners = ctx.facts.corners
    for patch in (~ctx.facts.patch_distinct).nonzero()[0].tolist():
        cycle = corners[patch].tolist()
        repeats = []
        for vertex in dict.fromkeys(cycle):
            where = [k for k, v in enumerate(cycle) if v == vertex]
            if len(where) > 1:
                repeats.append(f"vertex {vertex} is corner " + " and corner ".join(map(str, where)))
        yield Problem(
            f"/patches/{patch}",
            f"patch {patch} has corners {cycle}: {'; '.join(repeats)}; "
            "a patch needs four distinct corner vertices",
        )

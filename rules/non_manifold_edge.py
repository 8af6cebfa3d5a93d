"""AVA212 non-manifold-edge

What it checks
    No edge (R9: unordered pair of corner vertices) is used by more than two
    patches. Each such edge is reported once, at its third patch, naming every
    patch that uses it. Only patches with valid, non-folded corners take part
    (see AVA203).

Why it matters
    A surface edge bounds at most two faces. Three or more patches on one edge
    (fins, internal walls, duplicated faces) have no inside or outside there:
    booleans, offsetting, 3D printing and subdivision fail or guess.

Example
    ``the edge between vertices 0 and 1 is used by 3 patches: edge 0 of patch 0,
    edge 0 of patch 1, edge 2 of patch 2``.

Fix
    None: which patch is extra is a modelling decision (AVA204 removes exact
    duplicates).

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity

RULE = Rule(
    code="AVA212",
    name="non-manifold-edge",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="an edge used by more than two patches",
    marks="edge",
)


def check(ctx: Context) -> Iterator[Problem]:
    if ctx.facts.edges_clean:
        return  # a small clean model, known without the edge table
    table = ctx.facts.edges
    for group in table.non_manifold.tolist():
        start = int(table.group_start[group])
        size = int(table.group_size[group])
        uses = range(start, start + size)
        low, high = sorted((int(table.start[start]), int(table.end[start])))
        listing = ", ".join(f"edge {int(table.side[e])} of patch {int(table.patch[e])}" for e in uses)
        yield Problem(
            f"/patches/{int(table.patch[start + 2])}",
            f"the edge between vertices {low} and {high} is used by {size} patches: {listing}; "
            "an edge may bound at most two patches",
            data={"patches": [int(table.patch[e]) for e in uses], "sides": [int(table.side[e]) for e in uses]},
            key=f"side {int(table.side[start + 2])}",
        )

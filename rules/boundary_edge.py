"""AVA214 boundary-edge

What it checks
    Reports every edge (R9: unordered pair of corner vertices) that only one
    patch uses: where the surface is open. Off by default; select it for models
    that must be closed (solids, 3D printing). Only patches with valid,
    non-folded corners take part (see AVA203).

    On a file whose decoding stopped early (AVA103, AVA104) this rule does not
    run: what it looks for may stand in the part that was not read.

Why it matters
    A closed model with a boundary edge has a hole. For open models (a sheet,
    a terrain) boundary edges are expected, which is why the rule is off by
    default and its findings are info.

Example
    ``edge 0 of patch 0 (vertex 0 to vertex 1) is used by no other patch: the
    surface is open there``.

Fix
    None: close the surface in the modelling tool.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity

RULE = Rule(
    code="AVA214",
    name="boundary-edge",
    severity=Severity.INFO,
    fix_applicability=None,
    summary="an edge used by one patch only (the surface is open)",
    default_enabled=False,
    needs_whole_file=True,
    marks="edge",
)


def check(ctx: Context) -> Iterator[Problem]:
    table = ctx.facts.edges
    for entry in table.boundary.tolist():
        patch, side = int(table.patch[entry]), int(table.side[entry])
        yield Problem(
            f"/patches/{patch}",
            f"edge {side} of patch {patch} (vertex {int(table.start[entry])} to vertex {int(table.end[entry])}) "
            "is used by no other patch: the surface is open there; close it if the model should be solid",
            data={"patch": patch, "side": side},
            key=f"side {side}",
        )

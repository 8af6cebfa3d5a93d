"""AVA213 inconsistent-orientation

What it checks
    Two patches that share an edge walk it in opposite directions (R9): one
    from vertex a to b, the other from b to a, so that their corner orders
    (R5) agree on which side is the front. Reported once per shared edge, at
    the later patch. Edges used by more than two patches are AVA212's.

Why it matters
    A patch walked the other way has its normal flipped: it renders inside out,
    back-face culling removes it, and the surface has no consistent inside.

Example
    ``patch 1 walks edge 3 from vertex 1 to vertex 4, the same direction as edge 1
    of patch 0``.

Fix
    None: which side of the surface is the front is a modelling decision;
    reverse the corner order of the flipped patches in the modelling tool.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity

RULE = Rule(
    code="AVA213",
    name="inconsistent-orientation",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="two patches walk a shared edge in the same direction",
    marks="edge",
)


def check(ctx: Context) -> Iterator[Problem]:
    if ctx.facts.edges_clean:
        return  # a small clean model, known without the edge table
    shared = ctx.facts.shared
    for pair in shared.same_direction.nonzero()[0].tolist():
        first, second = int(shared.first[pair]), int(shared.second[pair])
        start, end = int(shared.start[pair]), int(shared.end[pair])
        yield Problem(
            f"/patches/{second}",
            f"patch {second} walks edge {int(shared.second_side[pair])} from vertex {start} to vertex {end}, "
            f"the same direction as edge {int(shared.first_side[pair])} of patch {first}; "
            "neighbouring patches must walk a shared edge in opposite directions",
            data={
                "first": first, "first_side": int(shared.first_side[pair]),
                "second": second, "second_side": int(shared.second_side[pair]),
            },
            key=f"side {int(shared.second_side[pair])}",
        )

"""AVA211 edge-crack

What it checks
    Two patches that share an edge (R9: the same unordered pair of corner
    vertices) have the same boundary curve there: the edge's two interior
    control points of one patch lie within ``edge-tolerance`` times the
    bounding-box diagonal (of the finite vertices) of the corresponding points
    of the other. Points correspond in reverse order when the patches walk the
    edge in opposite directions, in the same order otherwise (R9). When the
    diagonal is 0 the tolerance is 0 and the points must be equal. Only edges
    shared by exactly two patches are compared (AVA212 reports the others), and
    a pair with a non-finite interior point is left to AVA202.

Why it matters
    The corners meet but the curves between them do not: the tessellated
    surface shows a hairline crack along the edge, visible as a seam of
    background pixels and fatal for 3D printing or meshing.

Example
    ``edge 1 of patch 3 and edge 3 of patch 4 (vertices 1 and 6) differ by up to
    0.25: control point p9 of patch 4 is (1, 0.58, 0.25), patch 3 has (1, 0.58, 0)``.

Fix
    Unsafe: the interior control points of both edges are snapped to their
    mean, so both patches' controls change and the curve becomes identical.

Options
    - `edge-tolerance` (default: 1e-06): largest distance between corresponding interior control points, as a fraction of the bounding-box diagonal.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis import edit
from avalint.analysis.facts import EDGE_INTERIOR, format_number, format_point
from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.codec import layout as L
from avalint.format.model import Model

RULE = Rule(
    code="AVA211",
    name="edge-crack",
    severity=Severity.WARNING,
    fix_applicability=Applicability.UNSAFE,
    summary="two patches share an edge but its interior control points differ beyond tolerance",
    fix_summary="snap both edges' interior control points to their mean",
    options=("edge-tolerance",),
    marks="edge",
)


def check(ctx: Context) -> Iterator[Problem]:
    facts = ctx.facts
    if facts.edges_clean:
        return  # a small clean model, known without the edge table
    shared = facts.shared
    if not len(shared.unequal):
        return  # the common case: every shared edge's interior points are equal, 0 apart
    tolerance = facts.edge_tolerance
    if not (shared.distance > tolerance).any():
        return  # no pair apart beyond tolerance (NaN compares false)
    with np.errstate(invalid="ignore"):
        # Two columns: elementwise on them is much faster than a reduction along axis 1.
        first_gap, second_gap = shared.distance[:, 0], shared.distance[:, 1]
        finite = np.isfinite(first_gap) & np.isfinite(second_gap)
        cracked = finite & (np.maximum(first_gap, second_gap) > tolerance)
    controls = ctx.model.patches.controls
    for pair in cracked.nonzero()[0].tolist():
        first, second = int(shared.first[pair]), int(shared.second[pair])
        first_side, second_side = int(shared.first_side[pair]), int(shared.second_side[pair])
        same = bool(shared.same_direction[pair])
        worst = int(np.argmax(shared.distance[pair]))  # in the first patch's walking order
        first_slot = int(EDGE_INTERIOR[first_side][worst])
        second_slot = int(EDGE_INTERIOR[second_side][worst if same else 1 - worst])
        name = L.CONTROL_NAMES[second_slot]
        yield Problem(
            f"/patches/{second}/controls/{name}",
            f"edge {first_side} of patch {first} and edge {second_side} of patch {second} "
            f"(vertices {int(shared.start[pair])} and {int(shared.end[pair])}) differ by up to "
            f"{format_number(shared.distance[pair, worst])}: control point {name} of patch {second} is "
            f"{format_point(controls[second, second_slot])}, patch {first} has "
            f"{format_point(controls[first, first_slot])} (tolerance {format_number(tolerance)}); "
            "make the shared curve identical (unsafe fix: snap both to their mean)",
            data={
                "first": first,
                "first_side": first_side,
                "second": second,
                "second_side": second_side,
                "same_direction": same,
            },
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    columns = {
        key: [p.data[key] for p in problems]
        for key in ("first", "first_side", "second", "second_side", "same_direction")
    }
    return edit.snap_edges(model, **columns)

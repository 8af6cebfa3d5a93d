"""AVA202 non-finite-coordinate

What it checks
    Every coordinate of every vertex and every patch control point is a finite
    number: not NaN, not +Inf or -Inf.

Why it matters
    A single NaN poisons bounding boxes, normals and tessellation; renderers
    show holes or spikes, and nothing downstream can say where the point was
    meant to be.

Example
    ``vertex 12 is (nan, 0, 1): every coordinate must be a finite number`` at
    ``/vertices/12``, or ``control point p5 of patch 7 is (1, inf, 0)`` at
    ``/patches/7/controls/p5``.

Fix
    None: the intended position cannot be guessed. Re-export the model, or
    correct the point by hand.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from avalint.analysis.facts import format_point, vertex_offsets
from avalint.analysis.rule import Context, Crowd, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.format.codec import layout as L

RULE = Rule(
    code="AVA202",
    name="non-finite-coordinate",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="NaN or Inf in a vertex or control point",
)


def check(ctx: Context) -> Iterator[Problem | Crowd]:
    if not ctx.facts.vertices_finite:
        bad = (~ctx.facts.vertex_finite).nonzero()[0]
        # One crowd: a file can have millions of such vertices, and a held finding is then a row.
        yield Crowd(len(bad), partial(_explain, bad, ctx.model.vertices), vertex_offsets(ctx.model, bad), L.VERTEX_SIZE)
    if ctx.facts.controls_finite:
        return
    controls = ctx.model.patches.controls
    broken = ~np.isfinite(controls).all(axis=2)
    for patch, control in np.argwhere(broken).tolist():
        name = L.CONTROL_NAMES[control]
        yield Problem(
            f"/patches/{patch}/controls/{name}",
            f"control point {name} of patch {patch} is {format_point(controls[patch, control])}: "
            "every coordinate must be a finite number; re-export the model or correct the point",
        )


def _explain(bad: np.ndarray, vertices: np.ndarray, row: int) -> Problem:
    vertex = int(bad[row])
    return Problem(
        f"/vertices/{vertex}",
        f"vertex {vertex} is {format_point(vertices[vertex])}: every coordinate must be a finite number; "
        "re-export the model or correct the vertex",
    )

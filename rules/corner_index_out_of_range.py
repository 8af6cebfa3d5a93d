"""AVA201 corner-index-out-of-range

What it checks
    Every patch corner is an index into the vertex list: 0 <= index < N, where
    N is the file's vertex count (R5).

Why it matters
    A corner that names no vertex leaves the patch without a position; readers
    crash, read garbage memory, or drop the patch silently.

Example
    A file with 800 vertices whose patch 7 lists corners ``[12, 13, 913, 11]``:
    ``corner 2 of patch 7 is vertex 913, but the file has 800 vertices``.

Fix
    Unsafe: the patch is dropped (all of it, once, however many of its corners
    are out of range). The other patches keep their order and their textures.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.core.wording import plural
from avalint.format.model import Model

RULE = Rule(
    code="AVA201",
    name="corner-index-out-of-range",
    severity=Severity.ERROR,
    fix_applicability=Applicability.UNSAFE,
    summary="a patch corner index is < 0 or >= the vertex count",
    fix_summary="drop the patch",
    renumbering=1,
)


def check(ctx: Context) -> Iterator[Problem]:
    facts = ctx.facts
    if facts.all_corners_valid:
        return  # the common case, from the smallest and the largest corner alone
    count = facts.vertex_count
    for patch, corner in np.argwhere(~facts.corner_valid).tolist():
        vertex = int(facts.corners[patch, corner])
        yield Problem(
            f"/patches/{patch}/corners/{corner}",
            f"corner {corner} of patch {patch} is vertex {vertex}, but the file has "
            f"{plural(count, 'vertex', 'vertices')}; "
            f"a corner must be a vertex index from 0 to {count - 1}"
            if count
            else f"corner {corner} of patch {patch} is vertex {vertex}, but the file has no vertices",
            data={"patch": patch, "corner": corner},
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    drop = np.zeros(len(model.patches), bool)
    drop[[p.data["patch"] for p in problems]] = True
    return edit.drop_patches(model, drop)

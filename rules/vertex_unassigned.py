"""AVA505 vertex-unassigned

What it checks
    Bone vertex coverage: when the model has bones, every vertex a patch
    corner uses belongs to some bone (R13). Vertices no patch uses (AVA205's)
    and corner indices out of range (AVA201's) are not considered; a model
    without bones is not skinned and is never reported.

    On a file whose decoding stopped early (AVA103, AVA104) this rule does not
    run: what it looks for may stand in the part that was not read.

Why it matters
    A vertex no bone lists stays where it is while the skeleton moves: the
    surface tears or stretches to the origin pose. It usually means a vertex
    was added after skinning, or a bone's list was cut short.

Example
    A model with 3 bones whose patch 0 uses vertex 12, which no bone lists, is
    reported at ``/vertices/12``. A model with 3 bones none of which lists a
    vertex is reported once, at ``/bones`` ("3 bones, none lists a vertex: the
    rig has no skinning").

Fix
    None: only the author knows which bone should move the vertex. Assign it
    in the modelling tool.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from avalint.analysis.facts import vertex_offsets
from avalint.analysis.rule import Context, Crowd, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural
from avalint.format.codec.layout import VERTEX_SIZE
from avalint.format.model import Model

RULE = Rule(
    code="AVA505",
    name="vertex-unassigned",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="the model has bones, but a vertex used by a patch belongs to none; a rig without skinning is one "
    "finding at `/bones`",
    needs_whole_file=True,
    marks="vertex",
)


def check(ctx: Context) -> Iterator[Problem | Crowd]:
    model = ctx.model
    if not model.bones:
        return
    count = len(model.vertices)
    table = ctx.facts.bone_vertices
    owned = np.zeros(count, bool)
    owned[table.vertex[table.valid]] = True
    unassigned = (ctx.facts.vertex_used & ~owned).nonzero()[0]
    if not len(unassigned):
        return
    corners = model.patches.corners.reshape(-1).astype(np.int64)
    valid_corners = (corners >= 0) & (corners < count)
    if not any(len(bone.vertices) for bone in model.bones):
        yield _no_skinning(model, len(unassigned))
        return
    # The first patch using each vertex, for the message (corners are stored patch by patch).
    first_patch = np.full(count, -1, np.int64)
    corner_rows = valid_corners.nonzero()[0]
    listed, first = np.unique(corners[corner_rows], return_index=True)
    first_patch[listed] = corner_rows[first] // 4
    # One crowd: a file can have millions of such vertices, and a held finding is then a row.
    explain = partial(_explain, unassigned, first_patch[unassigned], len(model.bones))
    yield Crowd(len(unassigned), explain, vertex_offsets(model, unassigned), VERTEX_SIZE)


def _explain(unassigned: np.ndarray, patches: np.ndarray, bone_count: int, row: int) -> Problem:
    vertex, patch = int(unassigned[row]), int(patches[row])
    return Problem(
        f"/vertices/{vertex}",
        f"vertex {vertex} is used by patch {patch} but belongs to none of the {plural(bone_count, 'bone')}; "
        "assign it to the bone that should move it",
        data={"vertex": vertex, "patch": patch},
    )


def _no_skinning(model: Model, unassigned: int) -> Problem:
    """One finding for a rig whose bones list no vertex at all, instead of one per vertex."""
    count = len(model.bones)
    layout = model.layout
    offset = layout.bones[0].offset if layout is not None and layout.bones else None
    bones = "1 bone" if count == 1 else f"{count} bones"
    verb = "it lists no vertex" if count == 1 else "none lists a vertex"
    return Problem(
        "/bones",
        f"{bones}, {verb}: the rig has no skinning; assign the vertices the patches use to bones in the "
        "modelling tool, or drop the rig",
        offset=offset,
        data={"bones": count, "unassigned": unassigned},
    )

"""AVA502 bone-vertex-out-of-range

What it checks
    Every vertex index a bone lists (R13) names a vertex of the file: it is at
    least 0 and less than the vertex count.

Why it matters
    A skinning tool that follows the index reads past the vertex list: it
    crashes, or moves memory that is not a vertex. The index usually survives
    from before vertices were deleted, so the bone also lost a vertex it meant.

Example
    In a file with 800 vertices, bone 4 listing vertex 913 first is reported at
    ``/bones/4/vertices/0``.

Fix
    Unsafe: the index is removed from the bone's list. The bone then owns fewer
    vertices than its author meant; reassign them in the modelling tool if it
    matters.

Options
    None.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from avalint.diagnostics import Applicability, Severity
from avalint.rule import Problem, Rule
from avalint.rules.bone_name_encoding import display_name
from avalint.wording import plural

RULE = Rule(
    code="AVA502",
    name="bone-vertex-out-of-range",
    severity=Severity.ERROR,
    fix=Applicability.UNSAFE,
    summary="a bone vertex index < 0 or ≥ the vertex count",
    fix_summary="drop the index from the bone",
)


@dataclass(frozen=True)
class BoneVertices:
    """Every bone's vertex list as one table, in file order (one row a listed index).

    ``bone`` is the owner's index, ``position`` the row's place in its bone's
    list, ``vertex`` the index as stored and ``valid`` whether it names a
    vertex of the file. Built with one concatenate, so a model with 100 000
    bones costs one pass, not one array operation a bone.
    """

    bone: np.ndarray
    position: np.ndarray
    vertex: np.ndarray
    valid: np.ndarray


def bone_vertices(model) -> BoneVertices:
    bones = model.bones
    counts = np.fromiter((len(bone.vertices) for bone in bones), np.int64, len(bones))
    total = int(counts.sum())
    if total == 0:
        empty = np.zeros(0, np.int64)
        return BoneVertices(empty, empty, empty, np.zeros(0, bool))
    vertex = np.concatenate([bone.vertices for bone in bones]).astype(np.int64)
    bone = np.repeat(np.arange(len(bones), dtype=np.int64), counts)
    starts = np.cumsum(counts) - counts
    position = np.arange(total, dtype=np.int64) - np.repeat(starts, counts)
    valid = (vertex >= 0) & (vertex < len(model.vertices))
    return BoneVertices(bone, position, vertex, valid)


def bone_label(model, index: int) -> str:
    return f"bone {index} {display_name(model.bones[index].name)}"


def without_positions(model, problems):
    """A copy of ``model`` whose bones no longer list the entries named by ``problems``.

    Each problem's ``data`` has ``bone`` and ``positions`` (places in that
    bone's vertex list); every other bone is kept as it is.
    """
    dropped: dict[int, list[int]] = {}
    for problem in problems:
        dropped.setdefault(problem.data["bone"], []).extend(problem.data["positions"])
    bones = list(model.bones)
    for index, positions in dropped.items():
        bone = bones[index]
        keep = np.ones(len(bone.vertices), bool)
        keep[np.array(positions, np.intp)] = False
        bones[index] = replace(bone, vertices=bone.vertices[keep])
    return replace(model, bones=bones, layout=None, decoder_anomalies=[])


def check(ctx):
    model = ctx.model
    table = bone_vertices(model)
    count = len(model.vertices)
    for row in np.flatnonzero(~table.valid).tolist():
        bone, position, vertex = int(table.bone[row]), int(table.position[row]), int(table.vertex[row])
        reason = "an index cannot be negative" if vertex < 0 else f"the file has {plural(count, 'vertex', 'vertices')}"
        yield Problem(
            f"/bones/{bone}/vertices/{position}",
            f"entry {position} of {bone_label(model, bone)} is vertex {vertex}, but {reason}; "
            "remove the index or assign the vertex it meant",
            data={"bone": bone, "positions": [position], "vertex": vertex},
        )


def fix(model, problems, ctx):
    return without_positions(model, problems)

"""Pure model transformations for fixes: each returns a new model, the input untouched.

The returned model has ``layout=None`` and no decoder anomalies: it is about to
be encoded and decoded again before anything looks at it. Arrays are copied,
never written in place (a decoded model's arrays may be shared or read-only).

Index conventions: a patch corner or bone vertex index is *valid* when
0 <= index < N. Renumbering touches only valid indices; an invalid one stays
as it is (still out of range in the smaller list, for AVA201/AVA502 to report).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from avalint.analysis.facts import EDGE_INTERIOR
from avalint.format.codec import layout as L
from avalint.format.model import Model, Patches

if TYPE_CHECKING:
    from avalint.analysis.rule import Problem


def rebuilt(model: Model, **changes) -> Model:
    """``model`` with ``changes``, marked as not decoded from bytes."""
    return replace(model, **changes, layout=None, decoder_anomalies=[])


def drop_patches(model: Model, drop: np.ndarray) -> Model:
    """The model without the patches where ``drop`` (P,) is True.

    The other patches keep their order, and their textures stay attached to them.
    """
    patches = model.patches
    keep = ~np.asarray(drop, bool).reshape(len(patches))
    new_index = np.cumsum(keep) - 1
    textures = {int(new_index[old]): texture for old, texture in patches.textures.items() if keep[old]}
    kept = Patches(patches.corners[keep], patches.controls[keep], patches.attributes[keep], textures)
    return rebuilt(model, patches=kept)


def _renumber(indices: np.ndarray, mapping: np.ndarray) -> np.ndarray:
    """``indices`` with each valid index i replaced by mapping[i]; invalid ones as they were."""
    indices = np.asarray(indices, np.int64)
    valid = (indices >= 0) & (indices < len(mapping))
    result = indices.copy()
    result[valid] = mapping[indices[valid]]
    return result


def _remapped_bones(bones, mapping: np.ndarray) -> list:
    """Bones with their vertex indices mapped; an index mapped to -1 is dropped."""
    remapped = []
    for bone in bones:
        vertices = _renumber(bone.vertices, mapping)
        valid = (bone.vertices >= 0) & (bone.vertices < len(mapping))
        vertices = vertices[~valid | (vertices >= 0)]
        remapped.append(replace(bone, vertices=vertices.astype(np.int32)))
    return remapped


def remove_vertices(model: Model, remove: np.ndarray) -> Model:
    """The model without the vertices where ``remove`` (N,) is True.

    Every valid patch corner and bone vertex index is renumbered; a bone index
    naming a removed vertex is dropped from that bone. Removing a vertex that a
    patch corner still uses is a programming error (``ValueError``).
    """
    remove = np.asarray(remove, bool).reshape(len(model.vertices))
    keep = ~remove
    mapping = np.where(keep, np.cumsum(keep) - 1, -1).astype(np.int64)
    corners = _renumber(model.patches.corners, mapping)
    original = np.asarray(model.patches.corners, np.int64)
    lost = (corners < 0) & (original >= 0)
    if lost.any():
        patch, corner = (int(v) for v in np.argwhere(lost)[0])
        raise ValueError(
            f"vertex {int(original[patch, corner])} is removed, but corner {corner} of patch {patch} uses it"
        )
    patches = model.patches.copy()
    patches.corners = corners.astype(np.int32)
    return rebuilt(
        model,
        vertices=np.array(model.vertices[keep], np.float32),
        patches=patches,
        bones=_remapped_bones(model.bones, mapping),
    )


def weld_vertices(model: Model, into: np.ndarray) -> Model:
    """Every valid corner and bone index i replaced by ``into[i]`` (N,), a vertex index.

    The vertex list itself is unchanged: a vertex welded into another is left
    unused (AVA205 removes it later).
    """
    into = np.asarray(into, np.int64).reshape(len(model.vertices))
    if len(into) and (into.min() < 0 or into.max() >= len(into)):
        raise ValueError("weld targets must be vertex indices")
    patches = model.patches.copy()
    patches.corners = _renumber(model.patches.corners, into).astype(np.int32)
    return rebuilt(model, patches=patches, bones=_remapped_bones(model.bones, into))


def resolve_chains(into: np.ndarray) -> np.ndarray:
    """``into`` followed to its end: each vertex mapped to where its target finally goes.

    ``into`` must map every vertex to itself or to a lower index, so chains end.
    """
    into = np.asarray(into, np.int64).copy()
    while True:
        step = into[into]
        if np.array_equal(step, into):
            return into
        into = step


def snap_edges(
    model: Model,
    first: ArrayLike,
    first_side: ArrayLike,
    second: ArrayLike,
    second_side: ArrayLike,
    same_direction: ArrayLike,
) -> Model:
    """Both edges of each shared pair given their mean interior points (R9).

    Edge ``first_side[i]`` of patch ``first[i]`` and edge ``second_side[i]`` of
    patch ``second[i]`` are one curve; when they are walked in opposite
    directions the second's interior points correspond in reverse order. Both
    get the same float32 points afterwards, so the shared curve is identical.
    Each (patch, edge) may appear in one pair only.
    """
    first, first_side, second, second_side = (
        np.asarray(a, np.int64).reshape(-1) for a in (first, first_side, second, second_side)
    )
    same = np.asarray(same_direction, bool).reshape(-1)
    controls = np.array(model.patches.controls, np.float32)
    first_slots = EDGE_INTERIOR[first_side]  # (M, 2)
    second_slots = EDGE_INTERIOR[second_side]
    second_slots = np.where(same[:, None], second_slots, second_slots[:, ::-1])  # aligned with the first's order
    a = controls[first[:, None], first_slots].astype(np.float64)
    b = controls[second[:, None], second_slots].astype(np.float64)
    mean = ((a + b) / 2.0).astype(np.float32)
    controls[first[:, None], first_slots] = mean
    controls[second[:, None], second_slots] = mean
    patches = model.patches.copy()
    patches.controls = controls
    return rebuilt(model, patches=patches)


def repack_textures(model: Model, indices) -> Model:
    """The textures of these patches re-packed canonically (R14) from their pixels.

    Each is encoded at once and neither it nor the texture it replaces keeps
    its pixels: at most one texture's pixels are held at a time, however many
    there are (PackBits expands 64 : 1, R12).
    """
    textures = dict(model.patches.textures)
    for index in indices:
        repacked = textures[index].repacked()
        repacked.chunk  # noqa: B018 - encoded now, while its pixels are at hand
        repacked.release_pixels()
        textures[index].release_pixels()
        textures[index] = repacked
    patches = Patches(model.patches.corners, model.patches.controls, model.patches.attributes, textures)
    return rebuilt(model, patches=patches)


def without_positions(model: Model, problems: Iterable[Problem]) -> Model:
    """The model whose bones no longer list the entries named by ``problems``.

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
    return rebuilt(model, bones=bones)


def with_clamped_attributes(model: Model, problems: Sequence[Problem], low: np.float32, high: np.float32) -> Model:
    """The model whose attributes named by ``problems`` (``data``: ``patch``, ``attribute``) are clamped to
    [low, high]."""
    attributes = model.patches.attributes.copy()
    if problems:
        rows = np.array([p.data["patch"] for p in problems], np.intp)
        columns = np.array([L.ATTRIBUTE_INDEX[p.data["attribute"]] for p in problems], np.intp)
        attributes[rows, columns] = np.clip(attributes[rows, columns], low, high)
    patches = Patches(model.patches.corners, model.patches.controls, attributes, model.patches.textures)
    return rebuilt(model, patches=patches)

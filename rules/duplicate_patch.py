"""AVA204 duplicate-patch

What it checks
    No two patches have the same corner cycle, in any rotation or walking
    direction: ``[1, 2, 3, 4]``, ``[3, 4, 1, 2]`` and ``[4, 3, 2, 1]`` are one
    cycle. Only patches whose corners are all valid indices are compared
    (AVA201 reports the others).

Why it matters
    Two patches over the same corners are z-fighting copies (one drawn on top of
    the other), usually from an exporter that emitted a face twice; they also
    make every edge of the patch non-manifold.

Example
    ``patch 9 has the same corner cycle as patch 2: [5, 6, 7, 8] and [7, 6, 5, 8]``,
    reported at ``/patches/9``, the later one.

Fix
    Unsafe: the later patch of each duplicate is dropped (the first one, with
    its controls, attributes and texture, is kept). The other patches keep their
    order and their textures.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.model import Model

RULE = Rule(
    code="AVA204",
    name="duplicate-patch",
    severity=Severity.WARNING,
    fix_applicability=Applicability.UNSAFE,
    summary="two patches have the same corner cycle, in any rotation or direction",
    fix_summary="drop the later patch",
    renumbering=3,
)

# The 8 ways to read one cycle: 4 rotations, each forwards and backwards.
_VARIANTS = np.array(
    [[(r + k) % 4 for k in range(4)] for r in range(4)] + [[(r - k) % 4 for k in range(4)] for r in range(4)]
)


def canonical_cycles(corners: np.ndarray) -> np.ndarray:
    """(P, 4): each cycle read in its lexicographically smallest way."""
    variants = corners[:, _VARIANTS]  # (P, 8, 4)
    alive = np.ones(variants.shape[:2], bool)
    for column in range(4):
        values = np.where(alive, variants[:, :, column], np.iinfo(np.int64).max)
        alive &= values == values.min(axis=1, keepdims=True)
    return variants[np.arange(len(corners)), alive.argmax(axis=1)]


_AFTER = _VARIANTS[:4, 1]  # the corner after corner r, walking forwards
_BEFORE = _VARIANTS[4:, 1]  # the corner before it


def distinct_canonical_cycles(corners: np.ndarray) -> np.ndarray:
    """``canonical_cycles`` for cycles of four distinct corners, without the eight variants:
    start at the smallest corner and walk towards its smaller neighbour (one gather of
    the chosen variant, rows of ``_VARIANTS`` offset into the flattened corners)."""
    flat = corners.reshape(-1)
    smallest = np.argmin(corners, axis=1)
    base = np.arange(0, flat.size, 4)
    backwards = flat[base + _BEFORE[smallest]] < flat[base + _AFTER[smallest]]
    walk = _VARIANTS[smallest + 4 * backwards]
    walk += base[:, None]
    return flat[walk]


def _corner_set_hash(corners: np.ndarray) -> np.ndarray:
    """(P,) uint64: a hash of each patch's corners that ignores their order.

    Equal cycles (in any rotation or direction) always hash alike; the few other
    patches that collide are told apart by the exact comparison.
    """
    # Column by column, _ROWS_AT_ONCE rows at a time in two reused buffers: no (P, 4) temporaries, no
    # reduction along rows, and the buffers stay in cache.
    total = np.zeros(len(corners), np.uint64)
    buffers = np.empty((2, min(len(corners), _ROWS_AT_ONCE)), np.uint64)
    for begin in range(0, len(corners), _ROWS_AT_ONCE):
        rows = corners[begin : begin + _ROWS_AT_ONCE]
        mixed, shifted = buffers[:, : len(rows)]
        for column in range(4):
            np.multiply(rows[:, column], _MIX[0], out=mixed, dtype=np.uint64, casting="unsafe")
            np.right_shift(mixed, _SHIFT[0], out=shifted)
            mixed ^= shifted
            mixed *= _MIX[1]
            np.right_shift(mixed, _SHIFT[1], out=shifted)
            mixed ^= shifted
            total[begin : begin + len(rows)] += mixed
    return total


_ROWS_AT_ONCE = 1 << 15
_MIX = np.uint64(0x9E3779B97F4A7C15), np.uint64(0xBF58476D1CE4E5B9)
_SHIFT = np.uint64(29), np.uint64(32)


def check(ctx: Context) -> Iterator[Problem]:
    facts = ctx.facts
    if facts.small and len({frozenset(corners) for corners in facts.corner_lists}) == len(facts.corner_lists):
        return  # no two patches of a small model have the same corner set, let alone the same cycle
    patches = None if facts.all_corners_valid else facts.patch_valid.nonzero()[0]
    valid = facts.model.patches.corners if patches is None else facts.corners[patches]
    # One cheap sort of order-free hashes finds the candidates; only patches whose
    # hash is shared go through the exact canonical-cycle comparison.
    ordered = _corner_set_hash(valid)
    ordered.sort()
    if not (ordered[1:] == ordered[:-1]).any():
        return  # the common case: no two patches have the same corners, in any order
    hashes = _corner_set_hash(valid)  # again, in patch order (sorted in place above, to spare a copy)
    patches = np.arange(len(valid)) if patches is None else patches
    order = np.argsort(hashes)
    hashes = hashes[order]
    tied = np.zeros(len(order), bool)
    tied[1:] = hashes[1:] == hashes[:-1]
    tied[:-1] |= tied[1:]
    patches = np.sort(patches[order[tied]])
    if len(patches) < 2:
        return
    corners = facts.corners[patches]
    distinct = facts.patch_distinct[patches]
    cycles = np.empty_like(corners)
    cycles[distinct] = distinct_canonical_cycles(corners[distinct])
    cycles[~distinct] = canonical_cycles(corners[~distinct])
    # Valid corners are below 2**31: two of them pack into one int64 key.
    high = (cycles[:, 0] << 31) | cycles[:, 1]
    low = (cycles[:, 2] << 31) | cycles[:, 3]
    order = np.lexsort((low, high))  # stable: equal cycles in ascending patch order
    high, low = high[order], low[order]
    same = np.zeros(len(order), bool)
    same[1:] = (high[1:] == high[:-1]) & (low[1:] == low[:-1])
    first = np.maximum.accumulate(np.where(same, 0, np.arange(len(order))))
    for position in same.nonzero()[0].tolist():
        original = int(patches[order[first[position]]])
        later = int(patches[order[position]])
        yield Problem(
            f"/patches/{later}",
            f"patch {later} has the same corner cycle as patch {original}: "
            f"{facts.corners[later].tolist()} and {facts.corners[original].tolist()}; remove one of them",
            data={"patch": later, "original": original},
        )


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    drop = np.zeros(len(model.patches), bool)
    drop[[p.data["patch"] for p in problems]] = True
    return edit.drop_patches(model, drop)

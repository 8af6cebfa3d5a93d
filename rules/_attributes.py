"""Material attributes found wanting (R7): what AVA401, AVA402 and AVA403 share."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np

from avalint.analysis.facts import attribute_offsets
from avalint.analysis.rule import Context, Crowd, Problem
from avalint.format.codec import layout as L

_COLUMNS: dict[tuple[str, ...], list[int]] = {}  # the attribute columns of each tuple of names


def outside(ctx: Context, names: tuple[str, ...], low: np.float32, high: np.float32) -> np.ndarray | None:
    """The finite attributes among ``names`` below ``low`` or above ``high`` (f32 bounds, both allowed), by
    patch then attribute: (2, K) patch numbers and attribute columns (``attribute_crowd``'s), or None
    when there are none. NaN and ±Inf are AVA401's. ``names`` are in file order."""
    columns = _COLUMNS.get(names) or _COLUMNS.setdefault(names, [L.ATTRIBUTE_INDEX[name] for name in names])
    if ctx.facts.attributes_finite:
        lowest, highest = ctx.facts.attribute_extremes
        # Python floats compare as float32 would: the bounds and the extremes are float32 values.
        floor, ceiling = float(low), float(high)
        if min(map(lowest.__getitem__, columns)) >= floor and max(map(highest.__getitem__, columns)) <= ceiling:
            return None  # the common case, from the per-attribute extremes alone
    values = ctx.model.patches.attributes[:, columns]
    # Comparisons with NaN are false, so only finite and infinite values can be outside.
    patches, found = np.nonzero(np.isfinite(values) & ((values < low) | (values > high)))
    return np.stack([patches, np.asarray(columns, np.intp)[found]]) if len(patches) else None


def attribute_crowd(ctx: Context, found: np.ndarray, word: Callable[[int, str, float], str]) -> Crowd:
    """One crowd of the attributes ``found`` ((2, K): patch numbers and attribute columns, in file order):
    a file may have millions, and a held finding is then a row. ``word(patch, name, value)`` is the
    message (a module function, or a ``functools.partial`` of one)."""
    patches, columns = found
    values = ctx.model.patches.attributes[patches, columns]
    offsets = attribute_offsets(ctx.model, patches, columns)
    return Crowd(len(patches), partial(_explain, patches, columns, values, word), offsets, L.ATTRIBUTE_SIZE)


def _explain(patches: np.ndarray, columns: np.ndarray, values: np.ndarray, word: Callable[[int, str, float], str],
             row: int) -> Problem:
    patch, name, value = int(patches[row]), L.ATTRIBUTE_NAMES[int(columns[row])], float(values[row])
    return Problem(f"/patches/{patch}/attributes/{name}", word(patch, name, value),
                   data={"patch": patch, "attribute": name, "value": value})

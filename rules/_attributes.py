"""Material attributes outside a range (R7): what AVA402 and AVA403 share."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis.rule import Context
from avalint.format.codec import layout as L

_COLUMNS: dict[tuple[str, ...], list[int]] = {}  # the attribute columns of each tuple of names


def outside(
    ctx: Context, names: tuple[str, ...], low: np.float32, high: np.float32
) -> Iterator[tuple[int, str, float]]:
    """(patch, attribute, value) of each finite attribute among ``names`` below ``low`` or above ``high``
    (f32 bounds, both allowed), by patch then attribute; NaN and ±Inf are AVA401's."""
    columns = _COLUMNS.get(names) or _COLUMNS.setdefault(names, [L.ATTRIBUTE_INDEX[name] for name in names])
    if ctx.facts.attributes_finite:
        lowest, highest = ctx.facts.attribute_extremes
        # Python floats compare as float32 would: the bounds and the extremes are float32 values.
        floor, ceiling = float(low), float(high)
        if min(map(lowest.__getitem__, columns)) >= floor and max(map(highest.__getitem__, columns)) <= ceiling:
            return  # the common case, from the per-attribute extremes alone
    values = ctx.model.patches.attributes[:, columns]
    # Comparisons with NaN are false, so only finite and infinite values can be outside.
    patches, found = np.nonzero(np.isfinite(values) & ((values < low) | (values > high)))
    for patch, column in zip(patches.tolist(), found.tolist(), strict=True):
        yield patch, names[column], float(values[patch, column])

"""Material attributes outside a range (R7): what AVA402 and AVA403 share."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.codec import layout as L
from avalint.rule import Context


def outside(
    ctx: Context, names: tuple[str, ...], low: np.float32, high: np.float32
) -> Iterator[tuple[int, str, float]]:
    """(patch, attribute, value) of each finite attribute among ``names`` below ``low`` or above ``high``
    (f32 bounds, both allowed), by patch then attribute; NaN and ±Inf are AVA401's."""
    columns = np.array([L.ATTRIBUTE_INDEX[name] for name in names], np.intp)
    if ctx.facts.attributes_finite:
        lowest, highest = ctx.facts.attribute_range
        if lowest[columns].min(initial=low) >= low and highest[columns].max(initial=high) <= high:
            return  # the common case, from the per-attribute extremes alone
    values = ctx.model.patches.attributes[:, columns]
    # Comparisons with NaN are false, so only finite and infinite values can be outside.
    patches, found = np.nonzero(np.isfinite(values) & ((values < low) | (values > high)))
    for patch, column in zip(patches.tolist(), found.tolist(), strict=True):
        yield patch, names[column], float(values[patch, column])

"""AVA402 color-out-of-range

What it checks
    The color (``color_b``, ``color_g``, ``color_r``), transparency
    (``transp_b``, ``transp_g``, ``transp_r``) and specular color (``spec_b``,
    ``spec_g``, ``spec_r``) attributes of every patch (R7) lie within
    ``color-range``, bounds included. The bounds are compared as f32, the type
    the file stores. NaN and ±Inf are reported by AVA401, not here.

Why it matters
    Color components are fractions of full intensity. A red of 255 is an
    exporter that wrote 8-bit values where floats belong; a negative
    transparency makes a renderer subtract light.

Example
    Patch 7 with ``color_r`` = 255.0 is reported at
    ``/patches/7/attributes/color_r`` ("255.0, outside color-range [0.0, 1.0]").

Fix
    Unsafe: each reported component is clamped to the nearest bound of
    ``color-range``. This changes the material's look (255.0 becomes 1.0, not
    the 255/255 the exporter may have meant), so check the result.

Options
    - `color-range` (default: [0.0, 1.0]): the lowest and highest allowed color, transparency and specular color component, both inclusive.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from avalint.analysis import edit
from avalint.analysis.rule import Context, Crowd, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.model import Model
from avalint.rules._attributes import attribute_crowd, outside

RULE = Rule(
    code="AVA402",
    name="color-out-of-range",
    severity=Severity.WARNING,
    fix_applicability=Applicability.UNSAFE,
    summary="a color, transparency or specular color component outside color-range",
    fix_summary="clamp the component into color-range",
    options=("color-range",),
)

COLOR_ATTRIBUTES = (
    "color_b",
    "color_g",
    "color_r",
    "transp_b",
    "transp_g",
    "transp_r",
    "spec_b",
    "spec_g",
    "spec_r",
)


def f32_bounds(color_range: tuple[float, float]) -> tuple[np.float32, np.float32]:
    """The configured range as the f32 values the file's attributes are compared with."""
    low, high = color_range
    if abs(low) <= _F32_MAX and abs(high) <= _F32_MAX:
        return np.float32(low), np.float32(high)  # no overflow to silence (the usual range)
    with np.errstate(over="ignore"):
        return np.float32(low), np.float32(high)


_F32_MAX = float(np.finfo(np.float32).max)


def check(ctx: Context) -> Iterator[Crowd]:
    low, high = f32_bounds(ctx.options.color_range)
    found = outside(ctx, COLOR_ATTRIBUTES, low, high)
    if found is not None:
        yield attribute_crowd(ctx, found, partial(_word, float(low), float(high)))


def _word(low: float, high: float, patch: int, name: str, value: float) -> str:
    return (f"attribute {name} of patch {patch} is {value!r}, outside color-range [{low!r}, {high!r}]; "
            "store it as a fraction of full intensity, or widen color-range")


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    low, high = f32_bounds(ctx.options.color_range)
    return edit.with_clamped_attributes(model, problems, low, high)

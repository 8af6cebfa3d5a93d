"""AVA403 negative-attribute

What it checks
    The ambiance, roughness, roughness scale, reflectivity, refraction,
    specular size and specular intensity of every patch (R7) are not below 0.
    NaN and ±Inf are reported by AVA401, not here; -0.0 is not below 0.

Why it matters
    These are magnitudes: a negative roughness or specular size has no physical
    meaning, and renderers that take a power or a square root of it produce NaN
    pixels or crash.

Example
    Patch 7 with ``roughness`` = -0.25 is reported at
    ``/patches/7/attributes/roughness``.

Fix
    Unsafe: each reported attribute is set to 0. The material changes (a
    negative value may have been a sign error rather than "none"), so check
    the result.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis import edit
from avalint.analysis.rule import Context, Crowd, Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.model import Model
from avalint.rules._attributes import attribute_crowd, outside

RULE = Rule(
    code="AVA403",
    name="negative-attribute",
    severity=Severity.WARNING,
    fix_applicability=Applicability.UNSAFE,
    summary="ambiance, roughness, roughness scale, reflectivity, refraction, specular size or intensity below 0",
    fix_summary="clamp the attribute to 0",
)

MAGNITUDE_ATTRIBUTES = (
    "ambiance", "roughness", "roughness_scale", "reflectivity", "refraction", "spec_size", "spec_intensity",
)


def check(ctx: Context) -> Iterator[Crowd]:
    found = outside(ctx, MAGNITUDE_ATTRIBUTES, np.float32(0.0), np.float32(np.inf))
    if found is not None:
        yield attribute_crowd(ctx, found, _word)


def _word(patch: int, name: str, value: float) -> str:
    return (f"attribute {name} of patch {patch} is {value!r}, but it is a magnitude and cannot be below 0; "
            "set it to 0 or to the positive value meant")


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.with_clamped_attributes(model, problems, np.float32(0.0), np.float32(np.inf))

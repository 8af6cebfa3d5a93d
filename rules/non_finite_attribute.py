"""AVA401 non-finite-attribute

What it checks
    Every one of a patch's sixteen material attributes (R7: color, ambiance,
    roughness, roughness scale, reflectivity, transparency, refraction, specular
    color, size and intensity) is a finite number: not NaN, not +Inf or -Inf.

Why it matters
    A renderer multiplies these values into every shaded pixel; one NaN turns
    the whole patch black or spreads through blending to its neighbours. They
    are usually the trace of an exporter dividing by zero.

Example
    Patch 7 whose roughness is stored as the bytes ``0000c07f`` (NaN) is
    reported at ``/patches/7/attributes/roughness``.

Fix
    None: there is no value to recover. Set the attribute in the modelling tool
    and export again. AVA402 and AVA403 leave non-finite values to this rule.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from avalint.analysis.rule import Context, Crowd, Rule
from avalint.core.diagnostics import Severity
from avalint.rules._attributes import attribute_crowd

RULE = Rule(
    code="AVA401",
    name="non-finite-attribute",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="NaN or ±Inf in a material attribute",
)


def check(ctx: Context) -> Iterator[Crowd]:
    if ctx.facts.attributes_finite:
        return
    patches, columns = np.nonzero(~np.isfinite(ctx.model.patches.attributes))
    yield attribute_crowd(ctx, np.stack([patches, columns]), _word)


def _word(patch: int, name: str, value: float) -> str:
    return (f"attribute {name} of patch {patch} is {value!r}; material attributes must be finite numbers: "
            "set it in the modelling tool and export again")

"""AVA604 texture-not-power-of-two

What it checks
    Every texture's width and height are powers of two (1, 2, 4, … 1024 …).
    Textures with malformed dimensions (AVA305) are not judged. The rule is
    **off by default**: select it (``extend-select = ["AVA604"]``) or use the
    built-in ``strict`` profile.

Why it matters
    Older and mobile GPUs, and the mipmapping and texture compression of many
    engines, want power-of-two sides: another size is padded or resampled at
    load time, which costs memory and blurs the texture. Many projects accept
    other sizes, hence off by default.

Example
    Patch 3 with a 100 x 64 texture is reported at ``/patches/3/texture``
    ("its width 100 is not a power of two").

Fix
    None: resample the texture to the nearest power of two in an image editor.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.rules._budget import texture_sizes

RULE = Rule(
    code="AVA604",
    name="texture-not-power-of-two",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="a texture width or height that is not a power of two",
    default_enabled=False,
)


def _power_of_two(value: int) -> bool:
    return value & (value - 1) == 0


def check(ctx: Context) -> Iterator[Problem]:
    for index, width, height in texture_sizes(ctx.model):
        sides = [
            f"{name} {value}" for name, value in (("width", width), ("height", height)) if not _power_of_two(value)
        ]
        if sides:
            yield Problem(
                f"/patches/{index}/texture",
                f"the texture of patch {index} is {width} x {height}: its {' and its '.join(sides)} "
                f"{'is' if len(sides) == 1 else 'are'} not a power of two; resample it",
                data={"patch": index, "width": width, "height": height},
            )

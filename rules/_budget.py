"""What the budget rules (AVA601–AVA606, SPEC §2 group 6) share, and ``avalint info`` shows.

A budget is an option whose default is None ("not set": the rule reports
nothing). ``MEASURES`` gives each budget's value in a decoded model, None when
the decoding does not tell it (a count rejected as AVA104). On a file that
stopped early, the measures in ``LOWER_BOUNDS`` count what was read so far: a
lower bound (``at least`` in the message), which fails a budget only when it
already exceeds it. Nothing here allocates from a declared count.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from avalint.analysis.options import OPTIONS
from avalint.analysis.registry import decode_stops
from avalint.analysis.rule import Context, Problem
from avalint.format.model import Model

_VERTEX_COUNT_FIELDS = ("/header/magic", "/header/id", "/header/version", "/vertices")


def limit(ctx: Context, key: str) -> int | None:
    """The budget in force for ``key``; None when it is not set."""
    return getattr(ctx.options, OPTIONS[key].attribute)


def over(ctx: Context, key: str) -> str:
    """``over the budget of 8 (max-vertices, set in avalint.toml, profile mobile)``."""
    return f"over the budget of {limit(ctx, key)} ({ctx.options.limit_text(key)})"


def at_least(model: Model) -> str:
    """"at least " when the file stopped decoding: what was read is a lower bound."""
    return "at least " if model.stopped else ""


def texture_sizes(model: Model) -> Iterator[tuple[int, int, int]]:
    """(patch, width, height) of every texture whose dimensions are valid (AVA305's are not judged)."""
    for index, texture in sorted(model.patches.textures.items()):
        if texture.dimensions_valid:
            yield index, texture.width, texture.height


def vertex_count(model: Model) -> int | None:
    """The vertex count, when it decoded (a count the bytes cannot hold is not known)."""
    stops = decode_stops()
    stopped = any(a.code in stops and a.pointer in _VERTEX_COUNT_FIELDS for a in model.decoder_anomalies)
    return None if stopped else len(model.vertices)


def patch_count(model: Model) -> int | None:
    """The declared patch count once it fitted the bytes (R8 records may be cut short after it)."""
    return len(model.patches) if model.layout is None else model.layout.patch_count


def largest_side(model: Model) -> int:
    return max((max(width, height) for _, width, height in texture_sizes(model)), default=0)


def total_pixels(model: Model) -> int:
    return sum(width * height for _, width, height in texture_sizes(model))  # Python ints: no overflow


def deepest_bone(model: Model) -> tuple[int, int]:
    """(index of the first bone at the deepest level, that depth); (-1, 0) without bones.

    A root bone is at depth 1. R13 is pre-order, so a parent precedes its
    children: one pass, no recursion.
    """
    depths: list[int] = []
    best = (-1, 0)
    for index, bone in enumerate(model.bones):
        parent = bone.parent
        depth = depths[parent] + 1 if parent is not None and 0 <= parent < index else 1
        depths.append(depth)
        if depth > best[1]:
            best = (index, depth)
    return best


def file_size(model: Model) -> int | None:
    """The size of the file decoded; None for a model built in memory."""
    return None if model.layout is None else model.layout.size


MEASURES: dict[str, Callable[[Model], int | None]] = {
    "max-vertices": vertex_count,
    "max-patches": patch_count,
    "max-texture-side": largest_side,
    "max-total-texture-pixels": total_pixels,
    "max-bones": lambda model: len(model.bones),
    "max-bone-depth": lambda model: deepest_bone(model)[1],
    "max-file-size": file_size,
}
LOWER_BOUNDS = frozenset({"max-texture-side", "max-total-texture-pixels", "max-bones", "max-bone-depth"})


def over_budget(
    ctx: Context,
    key: str,
    pointer: str,
    value_of: Callable[[Model], int | None],
    said: Callable[[int], str],
    advice: str,
) -> Iterator[Problem]:
    """The one finding of a budget on a single value: ``value_of`` gives it (None: not known), ``said``
    words it ("the file has 6 patches"), ``advice`` ends the message; nothing is computed when the
    limit is not set."""
    budget = limit(ctx, key)
    value = None if budget is None else value_of(ctx.model)
    if value is not None and budget is not None and value > budget:
        yield Problem(pointer, f"{said(value)}, {over(ctx, key)}; {advice}", data={"value": value, "limit": budget})


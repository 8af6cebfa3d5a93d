"""What the budget rules (AVA601–AVA606, SPEC §2 group 6) share.

A budget is an option whose default is None ("not set": the rule reports
nothing). A value is judged only when the decoding tells it: a count that was
decoded, or what a file that stopped early holds so far, which is a lower
bound (``at least`` in the message) and fails the budget only when it already
exceeds it. Nothing here allocates from a declared count.
"""

from __future__ import annotations

from avalint.model import DECODE_STOPS, Model
from avalint.options import OPTIONS
from avalint.rule import Context


def limit(ctx: Context, key: str) -> int | None:
    """The budget in force for ``key``; None when it is not set."""
    return getattr(ctx.options, OPTIONS[key].attribute)


def over(ctx: Context, key: str) -> str:
    """``over the budget of 8 (max-vertices, set in avalint.toml, profile mobile)``."""
    return f"over the budget of {limit(ctx, key)} ({ctx.options.limit_text(key)})"


def at_least(model: Model) -> str:
    """"at least " when the file stopped decoding: what was read is a lower bound."""
    return "at least " if model.stopped else ""


def stopped_at(model: Model, pointers: tuple[str, ...]) -> bool:
    """Decoding stopped at one of these fields (so what they hold is not known)."""
    return any(a.code in DECODE_STOPS and a.pointer in pointers for a in model.decoder_anomalies)


def texture_sizes(model: Model):
    """(patch, width, height) of every texture whose dimensions are valid (AVA305's are not judged)."""
    for index, texture in sorted(model.patches.textures.items()):
        if texture.dimensions_valid:
            yield index, texture.width, texture.height

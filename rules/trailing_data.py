"""AVA106 trailing-data

What it checks
    Nothing follows the end id (R4): the file ends on the last byte of the
    4-byte end id. A file without bones followed by bytes (or by a second
    file) is read as what it is (R13a): where the bone tree would stop and the
    header id stands right after the reserved field, that is the end id and
    the rest is trailing data.

Why it matters
    Bytes after the end id are invisible to every AVA reader. They are often
    left-overs of a file overwritten by a shorter one, a second model appended
    by mistake, or data hidden in the file.

Example
    A valid model followed by ``00 00 00 00 0a``: 5 trailing bytes.

Fix
    Unsafe: the trailing bytes are dropped. Nothing the format defines
    changes, but bytes of the file are lost, so the fix needs
    ``--unsafe-fixes``.

Options
    None.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis import edit
from avalint.analysis.rule import Context, Problem, Rule, problems_from_anomalies
from avalint.core.diagnostics import Applicability
from avalint.format import codes
from avalint.format.model import Model

RULE = Rule.decoded(
    codes.TRAILING_DATA,
    fix_applicability=Applicability.UNSAFE,
    summary="bytes after the end id",
    fix_summary="drop the bytes after the end id",
)


def check(ctx: Context) -> Iterable[Problem]:
    return problems_from_anomalies(ctx, RULE.code, advice="run `avalint fix --unsafe-fixes` to drop them")


def fix(model: Model, problems: list[Problem], ctx: Context) -> Model:
    return edit.rebuilt(model, trailing=b"")

"""AVA606 file-size-budget

What it checks
    The file is at most ``max-file-size`` bytes. Without the option set the
    rule reports nothing. The size is the file's, whatever its content: a file
    that does not decode is judged too.

Why it matters
    Download size, install size and repository size are budgets of their own:
    an asset store or a mobile title caps them, and a model over its size is
    usually one with textures or detail the target cannot use.

Example
    With ``max-file-size = 1048576``, a file of 1500000 bytes is reported
    ("the file is 1500000 bytes, over the budget of 1048576 (max-file-size,
    set in pyproject.toml)").

Fix
    None: reduce the model or its textures, or check it with a profile that
    allows more.

Options
    - `max-file-size` (default: none): the most bytes a file may have.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural
from avalint.rules._budget import file_size, over_budget

RULE = Rule(
    code="AVA606",
    name="file-size-budget",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="the file is larger than `max-file-size` bytes",
    options=("max-file-size",),
)


def check(ctx: Context) -> Iterable[Problem]:
    # the size is None for a model built in memory
    return over_budget(
        ctx, "max-file-size", "", file_size,
        lambda size: f"the file is {plural(size, 'byte')}",
        "reduce the model or its textures",
    )

"""AVA602 patch-budget

What it checks
    The file has at most ``max-patches`` patches. Without the option set the
    rule reports nothing. The patch count is judged as declared once it has
    been checked against the bytes, so a file cut inside its patch records is
    judged too; a count rejected as AVA104 is not known, and is not judged.

Why it matters
    Every patch is tessellated at run time: the patch count drives the
    triangle count and the draw cost of a model on the devices a project
    targets. A budget per profile (mobile, desktop) keeps assets within them.

Example
    With ``max-patches = 1000``, a file of 1536 patches is reported at
    ``/patches`` ("the file has 1536 patches, over the budget of 1000
    (max-patches, set in avalint.toml)").

Fix
    None: simplify the model, or check it with a profile that allows more.

Options
    - `max-patches` (default: none): the most patches a file may have.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural
from avalint.rules._budget import over_budget, patch_count

RULE = Rule(
    code="AVA602",
    name="patch-budget",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="more patches than `max-patches`",
    options=("max-patches",),
)


def check(ctx: Context) -> Iterable[Problem]:
    return over_budget(
        ctx, "max-patches", "/patches", patch_count,
        lambda count: f"the file has {plural(count, 'patch', 'patches')}",
        "simplify the model, or check it with a profile that allows more",
    )

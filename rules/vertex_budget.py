"""AVA601 vertex-budget

What it checks
    The file has at most ``max-vertices`` vertices. Without the option set the
    rule reports nothing. The count is judged when it decoded: on a file cut
    later on it is still known; a count rejected as AVA104 is not, and is not
    judged (nothing is allocated from it).

Why it matters
    A title sets budgets for its assets: a mobile build affords fewer vertices
    than a cinematic. A model over its budget costs memory and frame time on
    every device it ships to, and is cheaper to catch when it is committed
    than when the build is profiled.

Example
    With ``max-vertices = 5000``, a file of 6144 vertices is reported at
    ``/vertices`` ("the file has 6144 vertices, over the budget of 5000
    (max-vertices, set in pyproject.toml, profile mobile)").

Fix
    None: reduce the model in the modelling tool, or give it a profile with a
    larger budget.

Options
    - `max-vertices` (default: none): the most vertices a file may have.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural
from avalint.rules._budget import over_budget, vertex_count

RULE = Rule(
    code="AVA601",
    name="vertex-budget",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="more vertices than `max-vertices`",
    options=("max-vertices",),
)

def check(ctx: Context) -> Iterable[Problem]:
    return over_budget(
        ctx, "max-vertices", "/vertices", vertex_count,
        lambda count: f"the file has {plural(count, 'vertex', 'vertices')}",
        "reduce the model, or check it with a profile that allows more",
    )

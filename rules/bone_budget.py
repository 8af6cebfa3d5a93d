"""AVA605 bone-budget

What it checks
    The file has at most ``max-bones`` bones, and its bone tree is at most
    ``max-bone-depth`` levels deep (a root bone is at depth 1, its children at
    depth 2). Each limit is judged only when it is set. On a file whose
    decoding stopped inside the bone tree, the bones read so far are a lower
    bound: a limit they already exceed is reported ("at least").

Why it matters
    Skinning cost grows with the bone count, and engines cap it (a mobile
    skinning shader takes a fixed number of bone matrices). Deep chains cost
    a matrix product per level every frame and often betray an exporter that
    chained siblings as children.

Example
    With ``max-bones = 64``, a rig of 80 bones is reported at ``/bones``; with
    ``max-bone-depth = 8``, a chain whose bone 11 is at depth 12 is reported at
    ``/bones/11``, the first bone at the deepest level.

Fix
    None: simplify the rig in the modelling tool, or check it with a profile
    that allows more.

Options
    - `max-bones` (default: none): the most bones a file may have.
    - `max-bone-depth` (default: none): the most levels the bone tree may have (a root bone is at depth 1).
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural
from avalint.rules._budget import at_least, deepest_bone, limit, over

RULE = Rule(
    code="AVA605",
    name="bone-budget",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="more bones than `max-bones`, or a bone tree deeper than `max-bone-depth`",
    options=("max-bones", "max-bone-depth"),
)


def check(ctx: Context) -> Iterator[Problem]:
    model = ctx.model
    count_limit = limit(ctx, "max-bones")
    if count_limit is not None and len(model.bones) > count_limit:
        layout = model.layout
        yield Problem(
            "/bones",
            f"the file has {at_least(model)}{plural(len(model.bones), 'bone')}, {over(ctx, 'max-bones')}; "
            "simplify the rig",
            offset=layout.bones[0].offset if layout is not None and layout.bones else None,
            data={"value": len(model.bones), "limit": count_limit},
        )
    depth_limit = limit(ctx, "max-bone-depth")
    if depth_limit is not None:
        index, depth = deepest_bone(model)
        if depth > depth_limit:
            yield Problem(
                f"/bones/{index}",
                f"the bone tree is {at_least(model)}{depth} levels deep (bone {index} is at depth {depth}), "
                f"{over(ctx, 'max-bone-depth')}; flatten the chain",
                data={"bone": index, "value": depth, "limit": depth_limit},
            )

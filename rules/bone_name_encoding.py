"""AVA508 bone-name-encoding

What it checks
    Every byte of every bone name is printable ASCII (0x20 to 0x7e). The
    format stores names as raw NUL-terminated bytes (R13) and says nothing of
    an encoding, so anything else is read differently by different tools.

Why it matters
    Animation scripts and rigs find bones by name. A name in Latin-1, UTF-8 or
    with a control character shows up garbled in one tool and does not match in
    another, and the rig silently loses that bone.

Example
    Bone 4 named ``b"h\\xe4nd"`` (Latin-1 "händ") is reported at
    ``/bones/4/name`` as ``"h\\xe4nd"``: byte 1 is 0xe4.

Fix
    None: only the author knows what the name should say. Rename the bone in
    printable ASCII.

Options
    None.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity
from avalint.core.wording import plural, quoted_name

RULE = Rule(
    code="AVA508",
    name="bone-name-encoding",
    severity=Severity.WARNING,
    fix_applicability=None,
    summary="a bone name holds bytes other than printable ASCII",
)

_NOT_PRINTABLE = re.compile(rb"[^\x20-\x7e]")


def check(ctx: Context) -> Iterator[Problem]:
    for index, bone in enumerate(ctx.model.bones):
        found = _NOT_PRINTABLE.search(bone.name)
        if found is None:
            continue
        position = found.start()
        byte = bone.name[position]
        count = len(_NOT_PRINTABLE.findall(bone.name))
        yield Problem(
            f"/bones/{index}/name",
            f"the name of bone {index} is {quoted_name(bone.name)}: "
            f"{plural(count, 'byte')} {'is' if count == 1 else 'are'} not printable ASCII, "
            f"the first is 0x{byte:02x} at byte {position}; rename the bone in printable ASCII (0x20-0x7e)",
            data={"bone": index, "position": position, "byte": byte, "count": count},
        )

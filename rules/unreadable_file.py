"""AVA100 unreadable-file

What it checks
    The path given to avalint can be read: it exists, is a regular file
    (not a directory, a FIFO or a device, named or met by a walk) and may be
    opened. A member of an archive is read too: one larger than
    `max-archive-member` ("member too large"), a link member, a GNU or pax
    sparse member, or one whose name climbs out of the archive (`../`) is
    reported by name and never followed. An archive is reported whole when its
    entries overlap (a zip bomb) or when it decompresses more than
    `max-archive-bytes`, after the members read before that.

Why it matters
    A CI job that silently skips a file it cannot read passes while checking
    nothing. avalint reports the path and goes on with the other files.

Example
    ``avalint check missing.ava`` reports
    ``missing.ava: AVA100 [error] missing.ava could not be read: No such file or directory``.

Fix
    None: make the file readable, or stop naming it.

Options
    - `max-archive-member` (default: 268435456): the most bytes an archive member may hold, counted as it is read, before it is reported and not checked.
"""

from __future__ import annotations

from collections.abc import Iterable

from avalint.analysis.rule import Context, Problem, Rule
from avalint.core.diagnostics import Severity

RULE = Rule(
    code="AVA100",
    name="unreadable-file",
    severity=Severity.ERROR,
    fix_applicability=None,
    summary="the path could not be read (missing, a directory, no permission)",
    options=("max-archive-member",),
    reports_unreadable=True,
)


def check(ctx: Context) -> Iterable[Problem]:
    """Reading happens before decoding: the engine reports AVA100 itself."""
    return ()

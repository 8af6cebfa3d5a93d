"""The ``concise`` format: one line a finding, ``file:0xOFFSET: AVA301 [error] message``.

A finding ``avalint fix`` repairs (a safe fix, or an unsafe one with
``--unsafe-fixes``) carries ``[*]`` before its message, as in ruff.
A finding without a byte range (an unreadable file) drops the offset:
``file: AVA100 [error] message``. Every finding is listed (no flood control);
the summary line of the text format closes the list unless ``-q``.
"""

from __future__ import annotations

from collections.abc import Iterator

from avalint.core.diagnostics import Applicability, Severity
from avalint.reporting.reporters import Report, printable, summary_line

_ANSI = {Severity.ERROR: "\x1b[1;31m", Severity.WARNING: "\x1b[1;33m", Severity.INFO: "\x1b[1;36m"}
_BOLD, _RESET = "\x1b[1m", "\x1b[0m"


def _fixable(diagnostic, unsafe_fixes: bool) -> bool:
    """Whether ``avalint fix`` (with ``--unsafe-fixes`` when given) repairs it: ruff's ``[*]``."""
    fix = diagnostic.fix
    return fix is not None and (fix.applicability is Applicability.SAFE or unsafe_fixes)


def render(report: Report) -> str:
    return "".join(pieces(report))


def pieces(report: Report) -> Iterator[str]:
    """``render``'s text, a line at a time."""
    if report.statistics:
        # Imported here for start-up time: only this path needs it.
        from avalint.reporting.reporters.text import render_statistics

        yield render_statistics(report)
        return
    for file in report.files:
        name = printable(file.file)
        for index, d in enumerate(file.diagnostics):
            where = f"{name}:0x{d.offset:x}:" if d.offset is not None else f"{name}:"
            level = f"[{d.severity.value}]"
            if report.color:
                where = f"{_BOLD}{where}{_RESET}"
                level = f"{_ANSI[d.severity]}{level}{_RESET}"
            if index in file.accepted:
                level += " [accepted]"
            mark = "[*] " if _fixable(d, report.unsafe_fixes) else ""
            yield f"{where} {d.code} {level} {mark}{printable(d.message)}\n"
    summary = summary_line(report) if report.quiet == 0 else ""
    if summary:
        yield (f"{_BOLD}{summary}{_RESET}" if report.color else summary) + "\n"

"""The ``text`` format, for people: findings grouped by file, with a hex dump of the bytes.

Each finding shows its severity (colored), code, rule name, byte offset in hex
and pointer, the message, a short dump of the bytes it is about with those bytes
marked, and what ``avalint fix`` would do. One rule shows at most
``FLOOD_LIMIT`` findings per file, then "… and N more" (a file with 100 000
cracked edges does not print 100 000 findings). rich is imported here only.
"""

from __future__ import annotations

import io
from collections import Counter

from avalint.core.diagnostics import Diagnostic, Severity
from avalint.reporting.reporters import (
    DUMP_WIDTH,
    FLOOD_LIMIT,
    Excerpt,
    FileReport,
    Report,
    plural,
    printable,
    summary_line,
)

SEVERITY_STYLE = {Severity.ERROR: "bold red", Severity.WARNING: "bold yellow", Severity.INFO: "bold cyan"}
MARK_STYLE = "bold reverse"


def _console(report: Report):
    # Imported here for start-up time: only this path needs it.
    from rich.console import Console

    return Console(
        file=io.StringIO(),
        force_terminal=report.color,
        no_color=not report.color,
        color_system="standard" if report.color else None,
        width=max(report.width, 40),
        highlight=False,
        markup=False,
        emoji=False,
        soft_wrap=True,
    )


def render(report: Report) -> str:
    if report.statistics:
        return render_statistics(report)
    # Imported here for start-up time: only this path needs it.
    from rich.text import Text

    console = _console(report)
    for file in report.files:
        if not file.diagnostics and not file.omitted:
            continue
        console.print(Text(printable(file.file), style="bold underline"))
        if file.changed:
            console.print(Text("  (no bytes dumped: the file changed after it was checked)", style="dim"))
        hidden, names = _findings(console, file)
        for tally in file.omitted:  # counted, not held: never shown one by one
            hidden[tally.code] += tally.count
            names[tally.code] = tally.rule
        for code, count in sorted(hidden.items()):
            console.print(Text.assemble(
                "  ",
                (f"… and {count} more {code} {names[code]} in this file", "dim"),
                (" (machine formats and --statistics count them all)", "dim"),
            ))
        console.print()
    _summary(console, report)
    return console.file.getvalue()


def _findings(console, file: FileReport) -> tuple[Counter, dict[str, str]]:
    """Print the first ``FLOOD_LIMIT`` findings of each code; (how many were not shown, by code; names)."""
    shown: Counter = Counter()
    hidden: Counter = Counter()
    names: dict[str, str] = {}
    dumped: set[tuple] = set()  # (offset, length) of the bytes already dumped in this file's section
    for index, diagnostic in enumerate(file.diagnostics):
        shown[diagnostic.code] += 1
        names[diagnostic.code] = diagnostic.rule
        if shown[diagnostic.code] > FLOOD_LIMIT:
            hidden[diagnostic.code] += 1
            continue
        span = (diagnostic.offset, diagnostic.length)
        excerpt = file.excerpts.get(index)
        for line in _finding(diagnostic, file, excerpt, index in file.accepted, span in dumped):
            console.print(line)
        if excerpt is not None and diagnostic.offset is not None:
            dumped.add(span)
    return hidden, names


def _summary(console, report: Report) -> None:
    # Imported here for start-up time: only this path needs it.
    from rich.text import Text

    summary = summary_line(report) if report.quiet == 0 else ""
    if summary:
        console.print(Text(summary, style="bold"))


def _finding(d: Diagnostic, file: FileReport, excerpt: Excerpt | None, accepted: bool, repeated: bool = False):
    # Imported here for start-up time: only this path needs it.
    from rich.text import Text

    where = "" if d.offset is None else f"0x{d.offset:x}"
    span = "" if not d.length else f" ({plural(d.length, 'byte')})"
    head = Text.assemble(
        "  ",
        (f"{d.severity.value:<7}", SEVERITY_STYLE[d.severity]),
        " ",
        (d.code, "bold"),
        " ",
        (d.rule, "dim"),
    )
    if where:
        head.append("  at ")
        head.append(where + span, style="blue")
    if d.pointer:
        head.append("  ")
        head.append(printable(d.pointer), style="magenta")
    if accepted:
        head.append("  accepted (baseline)", style="dim")
    yield head
    yield Text("    " + printable(d.message))
    if repeated:
        # Several findings about one patch record (AVA214's edges): its bytes are dumped once.
        yield Text(f"    (the same bytes at 0x{d.offset:x} as dumped above)", style="dim")
    else:
        yield from _dump(d, file, excerpt)
    if d.fix is not None:
        label = (f"fix ({d.fix.applicability.value})", "green")
        yield Text.assemble("    ", label, f": {printable(d.fix.description)}")


def _dump(d: Diagnostic, file: FileReport, excerpt: Excerpt | None):
    """Hex rows around the finding, its bytes marked (style and a caret line under them)."""
    # Imported here for start-up time: only this path needs it.
    from rich.text import Text

    if d.offset is None:
        return
    if file.size is not None and d.offset >= file.size:
        yield Text(
            f"    (offset 0x{d.offset:x} is the end of the file: {plural(file.size, 'byte')} in all)", style="dim"
        )
        return
    if excerpt is None or not excerpt.data:
        return
    first = d.offset
    last = d.offset + max(d.length or 1, 1)  # exclusive
    end = excerpt.start + len(excerpt.data)
    for row_start in range(excerpt.start, min(end, last), DUMP_WIDTH):
        row = excerpt.data[row_start - excerpt.start : row_start - excerpt.start + DUMP_WIDTH]
        yield from _row(row_start, row, first, last)
    if last > end:
        yield Text(f"    … {plural(last - end, 'more byte')} of this finding not shown", style="dim")


def _row(row_start: int, row: bytes, first: int, last: int):
    """One hex row (offset, bytes, ASCII) with the bytes in ``[first, last)`` marked, and its caret line."""
    # Imported here for start-up time: only this path needs it.
    from rich.text import Text

    line = Text("    ")
    line.append(f"{row_start:08x}", style="dim")
    line.append("  ")
    carets = [" "] * (DUMP_WIDTH * 3)
    ascii_part = Text()
    for k, byte in enumerate(row):
        position = row_start + k
        marked = first <= position < last
        line.append(f"{byte:02x}", style=MARK_STYLE if marked else "")
        line.append(" ")
        ascii_part.append(chr(byte) if 0x20 <= byte < 0x7F else ".", style=MARK_STYLE if marked else "dim")
        if marked:
            carets[3 * k] = carets[3 * k + 1] = "^"
            if position + 1 < last and k + 1 < len(row):
                carets[3 * k + 2] = "^"
    line.append(" " * (3 * (DUMP_WIDTH - len(row))))
    line.append(" ")
    line.append_text(ascii_part)
    yield line
    marks = "".join(carets).rstrip()
    if marks:
        yield Text(" " * 14 + marks, style="bold red")


def render_statistics(report: Report) -> str:
    """--statistics: one line per code found, the most frequent first."""
    # Imported here for start-up time: only this path needs it.
    from rich.text import Text

    console = _console(report)
    rows = report.statistics_rows()
    for row in rows:
        line = Text.assemble(
            (f"{row['count']:>7}", "bold"),
            "  ",
            (row["code"], "bold"),
            "  ",
            (f"{row['severity']:<7}", SEVERITY_STYLE[Severity(row["severity"])]),
            "  ",
            row["rule"],
        )
        fixes = _fixes(row, report.unsafe_fixes)
        if fixes:
            line.append(f"  ({fixes})", style="green")
        console.print(line)
    _summary(console, report)
    return console.file.getvalue()


def _fixes(row: dict, unsafe_fixes: bool) -> str:
    """A statistics row's fixes by kind, worded as the summary line words them."""
    safe, unsafe = row["safe_fixes"], row["unsafe_fixes"]
    if unsafe_fixes or not unsafe:
        return f"{row['fixable']} fixable" if row["fixable"] else ""
    if safe:
        return f"{safe} fixable, {unsafe} more with --unsafe-fixes"
    return f"{unsafe} fixable with --unsafe-fixes"

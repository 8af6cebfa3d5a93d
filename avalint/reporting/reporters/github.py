"""The ``github`` format: GitHub Actions workflow commands, one annotation a finding.

``::error file=robot.ava,line=1,title=AVA301 rle-overrun::message`` (warning is
``::warning``, info ``::notice``). Data is escaped as the runner expects (``%``,
CR, LF) and property values also escape ``:`` and ``,``. GitHub shows only
``ANNOTATIONS_PER_LEVEL`` annotations of each level per step (and
``ANNOTATIONS_PER_JOB`` per job); when there are more, a closing line says how
many the annotations leave out, so the log still lists every finding.
"""

from __future__ import annotations

from collections import Counter

from avalint.core.diagnostics import Severity
from avalint.reporting.reporters import Report, baseline_note, plural, printable

COMMAND = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice"}
ANNOTATIONS_PER_LEVEL = 10
ANNOTATIONS_PER_JOB = 50


def escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def render(report: Report) -> str:
    lines = []
    levels: Counter = Counter()
    for file in report.files:
        path = escape_property(printable(report.relative_path(file)))
        for index, d in enumerate(file.diagnostics):
            levels[d.severity] += 1
            where = [f"at 0x{d.offset:x}"] if d.offset is not None else []
            where += [d.pointer] if d.pointer else []
            title = escape_property(f"{d.code} {d.rule}" + (" (accepted)" if index in file.accepted else ""))
            # CR and LF first, as GitHub's line breaks; then every other control escaped.
            message = printable(escape_data(d.message + (f" ({', '.join(where)})" if where else "")))
            lines.append(f"::{COMMAND[d.severity]} file={path},line=1,title={title}::{message}")
    shown = {level: min(count, ANNOTATIONS_PER_LEVEL) for level, count in levels.items()}
    total = sum(levels.values())
    annotated = min(sum(shown.values()), ANNOTATIONS_PER_JOB)
    if total > annotated:
        by_level = ", ".join(
            plural(levels[level], level.value)
            for level in (Severity.ERROR, Severity.WARNING, Severity.INFO)
            if levels[level]
        )
        lines.append(
            f"avalint found {plural(total, 'finding')} ({by_level}); GitHub annotates at most "
            f"{ANNOTATIONS_PER_LEVEL} of each level per step and {ANNOTATIONS_PER_JOB} per job, "
            f"so {total - annotated} appear only in this log. "
            "--output-format concise lists them all; --output-format sarif feeds code scanning."
        )
    if baseline_note(report):
        lines.append(baseline_note(report))
    return "".join(line + "\n" for line in lines)

"""The ``rdjson`` format: reviewdog's Diagnostic Format, one ``DiagnosticResult`` object.

``reviewdog -f=rdjson`` reads it. Each finding is a diagnostic at line 1 of its
file (an AVA file has no lines; the byte offset and the pointer are in the
message), with its severity (``ERROR``, ``WARNING``, ``INFO``) and its code.
Accepted findings (SPEC §8) are left out, or with ``--show-accepted`` are kept
with "(accepted)" in their message. A finding's fix is not a suggestion
reviewdog could apply (it edits bytes, not lines): its description is in the
message. File names are written as the text format escapes them.
"""

from __future__ import annotations

from avalint.core.diagnostics import Diagnostic, Severity
from avalint.core.jsontext import json_text
from avalint.reporting.reporters import Report, printable

SEVERITY = {Severity.ERROR: "ERROR", Severity.WARNING: "WARNING", Severity.INFO: "INFO"}
SOURCE = {"name": "avalint"}


def _message(d: Diagnostic, accepted: bool) -> str:
    where = [f"at 0x{d.offset:x}"] if d.offset is not None else []
    where += [d.pointer] if d.pointer else []
    head = " ".join([d.rule, *where]) + (" (accepted)" if accepted else "")
    fix = "" if d.fix is None else f" [fix ({d.fix.applicability.value}): {d.fix.description}]"
    return f"{head}: {d.message}{fix}"


def result(report: Report) -> dict:
    """The ``DiagnosticResult`` of the run."""
    diagnostics = []
    for file in report.files:
        path = printable(report.relative_path(file))
        for index, d in enumerate(file.diagnostics):
            diagnostics.append({
                "message": printable(_message(d, index in file.accepted)),
                "location": {"path": path, "range": {"start": {"line": 1}}},
                "severity": SEVERITY[d.severity],
                "code": {"value": d.code},
            })
    # Nothing else: reviewdog refuses fields its format does not have (what --max-findings left out is
    # said on standard error).
    return {"source": SOURCE, "diagnostics": diagnostics}


def render(report: Report) -> str:
    return json_text(result(report)) + "\n"

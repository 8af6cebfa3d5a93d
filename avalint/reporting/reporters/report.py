"""The ``report`` format: one JSON object that says what was checked and how (provenance).

Like glTF-Validator's report, it is what an archive or an asset pipeline
stores beside the files: the tool and its version, the command line and the
times, the resolved configuration (rules selected, severities, options, the
baseline used), and per file its path, size, SHA-256, status (``checked``,
``unreadable``, or why it was not checked: ``timeout``, ``memory``, ``crashed``,
``error``; a file served from the cache is ``checked``), the rules that
ran and those skipped with the reason (``needs_whole_file`` after AVA103,
``per-file-ignores``, ``unreadable``), its counts by severity, the ``info``
summary (null, with ``"changed": true``, when the file no longer has the
SHA-256 of the bytes checked) and its diagnostics (SPEC §3 objects; accepted ones only with
``--show-accepted``, marked ``"accepted": true``). With ``--max-findings`` a file lists at
most that many; its ``omitted`` says how many more its ``counts`` hold, and the summary is
``"truncated": true``. A path that is not UTF-8 is spelled with ``\\xNN`` escapes and its
bytes given as hex in ``path_bytes`` (files and diagnostics alike).
``avalint/reporting/reporters/report.schema.json`` (shipped in the package; ``schema()``
reads it) describes it (JSON Schema, draft 2020-12).
"""

from __future__ import annotations

import json

from avalint.core.diagnostics import Severity
from avalint.core.jsontext import json_text
from avalint.reporting.reporters import FileReport, Report, diagnostic_object, escaped_text, spelled

FORMAT = 1
LEVELS = (Severity.ERROR, Severity.WARNING, Severity.INFO)


def _file(file: FileReport, report: Report) -> dict:
    facts = file.facts or {}
    diagnostics = []
    for index, d in enumerate(file.diagnostics):
        entry = diagnostic_object(d)
        if report.show_accepted:
            entry["accepted"] = index in file.accepted
        diagnostics.append(entry)
    new = file.new
    counts = {level.value: sum(1 for d in new if d.severity is level) for level in LEVELS}
    for tally in file.omitted:
        counts[tally.severity.value] += tally.count
    name = spelled(report.relative_path(file))
    found = {
        "path": name["file"],
        "configuration": facts.get("configuration"),  # the file's own (SPEC §5 hierarchy)
        "size": file.size,
        "sha256": facts.get("sha256"),
        "status": _status(file),
        "rules": facts.get("rules", {"run": [], "skipped": []}),
        "counts": counts,
        "info": facts.get("info"),
        "changed": file.changed,  # since its check: no info summary rather than one of other bytes
        "diagnostics": diagnostics,
    }
    if "path_bytes" in name:
        found["path_bytes"] = name["path_bytes"]
    if file.omitted:
        found["omitted"] = file.omitted_count  # counted in ``counts``, not in ``diagnostics``
    return found


def _status(file: FileReport) -> str:
    """``checked``, ``unreadable``, or why a file was not checked (``timeout``, ``memory``, ``crashed``, ``error``)."""
    if file.status is not None:
        return file.status
    return "checked" if file.size is not None else "unreadable"


NOT_CHECKED = ("timeout", "memory", "crashed", "error")


def document(report: Report) -> dict:
    files = [_file(file, report) for file in report.files]
    provenance = escaped_text(dict(report.provenance or {}))  # a command line may name a non-UTF-8 file
    configuration = provenance.pop("configuration", None)
    levels = report.by_severity()
    return {
        "avalint-report": FORMAT,
        "tool": {"name": "avalint", "version": report.version},
        "invocation": provenance,
        "configuration": configuration,
        "files": files,
        "summary": {
            "files": len(files),
            "checked": sum(1 for file in files if file["status"] == "checked"),
            "unreadable": sum(1 for file in files if file["status"] == "unreadable"),
            "not_checked": sum(1 for file in files if file["status"] in NOT_CHECKED),
            "counts": {level.value: levels[level] for level in LEVELS},
            "accepted": report.accepted,
            "stale": report.stale,
            "truncated": report.truncated,
            "omitted": report.omitted_count(),
        },
    }


def render(report: Report) -> str:
    return json_text(document(report)) + "\n"


def schema() -> dict:
    """The JSON Schema of this format, as shipped in the package."""
    # Imported here for start-up time: only this path needs it.
    from importlib.resources import files

    return json.loads(files("avalint.reporting.reporters").joinpath("report.schema.json").read_text(encoding="utf-8"))

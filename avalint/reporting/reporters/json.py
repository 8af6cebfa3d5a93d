"""The ``json`` format (one array of SPEC §3 diagnostic objects) and ``json-lines`` (one object a line).

Every finding is kept; nothing but the findings is written (no summary), so the
output is always valid JSON, an empty run included (``[]``). With
``--show-accepted`` every object says whether the baseline accepts it
(``"accepted": true``, SPEC §8). A file name that is not UTF-8 is spelled with
``\\xNN`` escapes and its bytes given as hex in ``path_bytes`` (``spelled``).
What ``--max-findings`` left out is said on standard error (an array has no
room for it); ``--statistics`` counts it.
"""

from __future__ import annotations

import json
from collections.abc import Iterator

from avalint.core.jsontext import json_text
from avalint.reporting.reporters import Report, diagnostic_object


def _objects(report: Report) -> Iterator[dict]:
    for file in report.files:
        for index, d in enumerate(file.diagnostics):
            entry = diagnostic_object(d)
            if report.show_accepted:
                entry["accepted"] = index in file.accepted
            yield entry


def pieces(report: Report) -> Iterator[str]:
    """``render``'s text a finding at a time (the array's items as ``json.dumps(…, indent=2)`` writes them)."""
    if report.statistics:
        yield render_statistics(report)
        return
    lead = "[\n  "
    for entry in _objects(report):
        # JSON text has no raw line break inside a string: every one is the layout's, indented a level.
        yield lead + json_text(entry).replace("\n", "\n  ")
        lead = ",\n  "
    yield "[]\n" if lead.startswith("[") else "\n]\n"


def pieces_lines(report: Report) -> Iterator[str]:
    """``render_lines``'s text, a line at a time."""
    rows = report.statistics_rows() if report.statistics else _objects(report)
    for entry in rows:
        yield json.dumps(entry) + "\n"


def render(report: Report) -> str:
    return "".join(pieces(report))


def render_lines(report: Report) -> str:
    return "".join(pieces_lines(report))


def render_statistics(report: Report) -> str:
    """--statistics: [{code, rule, severity, count, fixable}], the most frequent first."""
    return json_text(report.statistics_rows()) + "\n"

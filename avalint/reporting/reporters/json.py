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

from avalint.reporting.reporters import Report, diagnostic_object


def _objects(report: Report) -> list[dict]:
    objects = []
    for file in report.files:
        for index, d in enumerate(file.diagnostics):
            entry = diagnostic_object(d)
            if report.show_accepted:
                entry["accepted"] = index in file.accepted
            objects.append(entry)
    return objects


def render(report: Report) -> str:
    if report.statistics:
        return render_statistics(report)
    return json.dumps(_objects(report), indent=2) + "\n"


def render_lines(report: Report) -> str:
    if report.statistics:
        return "".join(json.dumps(row) + "\n" for row in report.statistics_rows())
    return "".join(json.dumps(entry) + "\n" for entry in _objects(report))


def render_statistics(report: Report) -> str:
    """--statistics: [{code, rule, severity, count, fixable}], the most frequent first."""
    return json.dumps(report.statistics_rows(), indent=2) + "\n"

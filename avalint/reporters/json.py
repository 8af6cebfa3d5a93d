"""The ``json`` format (one array of SPEC §3 diagnostic objects) and ``json-lines`` (one object a line).

Every finding is kept; nothing but the findings is written (no summary), so the
output is always valid JSON, an empty run included (``[]``).
"""

from __future__ import annotations

import json

from avalint.reporters import Report


def render(report: Report) -> str:
    if report.statistics:
        return render_statistics(report)
    return json.dumps([d.to_dict() for d in report.diagnostics], indent=2) + "\n"


def render_lines(report: Report) -> str:
    if report.statistics:
        return "".join(json.dumps(row) + "\n" for row in report.statistics_rows())
    return "".join(json.dumps(d.to_dict()) + "\n" for d in report.diagnostics)


def render_statistics(report: Report) -> str:
    """--statistics: [{code, rule, severity, count, fixable}], the most frequent first."""
    return json.dumps(report.statistics_rows(), indent=2) + "\n"

"""Reporters: diagnostics in, text out (SPEC §4 output formats).

Every reporter is a module with ``render(report: Report) -> str``; none of them
checks anything. ``FORMATS`` maps each ``--output-format`` name to its module.
"""

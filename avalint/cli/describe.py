"""Gather the provenance of a ``check`` run for the ``report`` and ``sarif`` formats.

The SHA-256 of each file is taken by the check as it reads the bytes (only for
these formats and those that read the file again); ``describe`` reads a file
again for its ``info`` summary only when it still has that SHA-256, and records
the command line, the times and the resolved configuration on the ``Report``.
"""

from __future__ import annotations

import os
import shlex
import sys
from datetime import UTC, datetime


def now() -> datetime:
    return datetime.now(UTC)


def timestamp(moment: datetime) -> str:
    """UTC as SARIF and the report write it: ``2026-12-16T15:13:25.123Z``."""
    return moment.strftime("%Y-%m-%dT%H:%M:%S.") + f"{moment.microsecond // 1000:03d}Z"


def describe(run, sources, reports, report, started: datetime, baseline_path, summaries: bool) -> None:
    """Fill ``report.provenance`` and each ``FileReport.facts`` (with ``summaries``, the
    ``info`` counts and the rules run, which mean decoding each file again)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.reading import read_again
    from avalint.reporting import provenance

    limit = run.options.max_texture_pixels
    for source, file in zip(sources, reports, strict=False):
        own = run.for_source(source).config.path  # the configuration closest to the file (SPEC §5)
        facts: dict = {"sha256": file.sha256, "info": None, "configuration": None if own is None else str(own)}
        stopped = False
        if summaries and file.path is not None and file.size is not None and file.sha256 is not None:
            data = read_again(file.path, file.size, file.sha256)
            if data is None:
                file.changed = True  # its summary would be of bytes never checked
            else:
                facts["info"], stopped = provenance.summary(data, limit)
        if summaries:
            selected = run.settings_for(source).selected
            facts["rules"] = provenance.rules_of(run.selected, selected, stopped, file.size is not None)
        file.facts = facts
    config = run.config
    report.provenance = {
        "command": [os.path.basename(sys.argv[0]) or "avalint", *sys.argv[1:]],
        "command_line": shlex.join([os.path.basename(sys.argv[0]) or "avalint", *sys.argv[1:]]),
        "working_directory": os.getcwd(),
        "started": timestamp(started),
        "finished": timestamp(now()),
        "configuration": {
            "file": None if config.path is None else str(config.path),
            "project_root": str(run.project_root),
            "selected": sorted(run.selected),
            "severity": {code: level.value for code, level in sorted(run.severity.items())},
            "options": provenance.options_of(run.options),
            "fail_on": run.fail_on.value,
            "unsafe_fixes": run.unsafe_fixes,
            "per_file_ignores": {pattern: list(codes) for pattern, codes in config.per_file_ignores},
            "exclude": list(run.excludes()),  # in force: the defaults or `exclude`, `extend-exclude`, the cache
            "baseline": None if baseline_path is None else str(baseline_path),
        },
    }

"""The ``gitlab`` format: GitLab Code Quality JSON (a code-climate subset).

One array; each finding is ``{description, check_name, fingerprint, severity,
location: {path, lines: {begin: 1}}}``. ``severity`` maps error to
``major``, warning to ``minor`` and info to ``info``. ``fingerprint`` is the
SHA-256 of the file's path and the finding's own fingerprint (SPEC §8: unique
within a file), so it is unique across the report; GitLab compares reports by
it to tell new findings from fixed ones. A path that is not UTF-8 is spelled
with ``\\xNN`` escapes, its bytes as hex in ``location.path_bytes``. Accepted
findings are left out, or with ``--show-accepted`` included with "(accepted)" in their description.
"""

from __future__ import annotations

import hashlib

from avalint.core.diagnostics import Severity
from avalint.core.jsontext import json_text
from avalint.reporting.reporters import Report, escaped_text, spelled

SEVERITY = {Severity.ERROR: "major", Severity.WARNING: "minor", Severity.INFO: "info"}


def issues(report: Report) -> list[dict]:
    found = []
    seen: set[str] = set()
    for file in report.files:
        path = report.relative_path(file)
        location: dict = {"path": spelled(path)["file"], "lines": {"begin": 1}}
        if "path_bytes" in spelled(path):
            location["path_bytes"] = spelled(path)["path_bytes"]
        for index, (d, own) in enumerate(zip(file.diagnostics, file.fingerprint_list(), strict=False)):
            digest = hashlib.sha256(f"{path}\0{own}".encode("utf-8", "surrogateescape")).hexdigest()
            while digest in seen:  # the same path twice in one run: still one fingerprint each
                digest = hashlib.sha256(digest.encode()).hexdigest()
            seen.add(digest)
            accepted = " (accepted)" if index in file.accepted else ""
            found.append({
                "description": escaped_text(f"{d.code} {d.rule}{accepted}: {d.message}"),
                "check_name": d.code,
                "fingerprint": digest,
                "severity": SEVERITY[d.severity],
                "location": location,
            })
    return found


def render(report: Report) -> str:
    return json_text(issues(report)) + "\n"

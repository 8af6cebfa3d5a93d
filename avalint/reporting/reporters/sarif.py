"""The ``sarif`` format: SARIF 2.1.0 as GitHub code scanning and other SARIF consumers read it.

One run; ``tool.driver.rules`` holds every rule's metadata (id, name, short and
full description, the documentation as help in text and Markdown, the
rule's page as ``helpUri`` when a documentation site is configured, its default level); each result
points at its file by a URI relative to the working directory (``uriBaseId``
``%SRCROOT%``), at line 1 with ``byteOffset``/``byteLength`` for the bytes, and
names the RFC 6901 pointer as its logical location. ``partialFingerprints`` are
built from code + pointer, never the offset, so a finding keeps its identity
when unrelated bytes before it change size.
"""

from __future__ import annotations

from pathlib import Path

from avalint.analysis import ruledocs
from avalint.core.diagnostics import Diagnostic, Severity
from avalint.core.jsontext import json_text
from avalint.reporting.fingerprint import SCHEME
from avalint.reporting.reporters import FileReport, Report, escaped_text

SCHEMA = "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
SRCROOT = "%SRCROOT%"
LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note"}
FINGERPRINT = SCHEME
# GitHub code scanning accepts at most this many results per run.
MAX_RESULTS = 25_000


def _rule(info) -> dict:
    rule = {
        "id": info.code,
        "name": info.name,
        "shortDescription": {"text": info.summary},
        "fullDescription": {"text": info.description},
        "defaultConfiguration": {"level": LEVEL[info.severity]},
        "properties": {"fix": info.fix},
    }
    if info.doc:
        doc = ruledocs.build(info.code, info.name, info.severity.value, info.fix, info.default_enabled, info.doc)
        rule["help"] = {"text": doc.text(), "markdown": doc.markdown(level=3)}
    address = ruledocs.url(info.code)
    if address is not None:
        rule["helpUri"] = address
    return rule



def _result(
    d: Diagnostic, index: int, file: FileReport, artifact: int, rule_index: dict[str, int], report: Report
) -> dict:
    uri, relative = report.uri(file)
    artifact_location: dict[str, object] = {"uri": uri, "index": artifact}
    if relative:
        artifact_location["uriBaseId"] = SRCROOT
    region: dict[str, int] = {"startLine": 1}
    if d.offset is not None:
        region["byteOffset"] = d.offset
        if d.length is not None:
            region["byteLength"] = d.length
    location: dict[str, object] = {"physicalLocation": {"artifactLocation": artifact_location, "region": region}}
    if d.pointer:
        name = d.pointer.rsplit("/", 1)[-1]
        location["logicalLocations"] = [{"name": name, "fullyQualifiedName": d.pointer, "kind": "element"}]
    result: dict[str, object] = {
        "ruleId": d.code,
        "level": LEVEL[d.severity],
        "message": {"text": d.message},
        "locations": [location],
        "partialFingerprints": {FINGERPRINT: file.fingerprint_list()[index]},
        "properties": {
            "rule": d.rule,
            "severity": d.severity.value,
            "pointer": d.pointer,
            "fix": None if d.fix is None else d.fix.to_dict(),
        },
    }
    if d.code in rule_index:
        result["ruleIndex"] = rule_index[d.code]
    if index in file.accepted:
        # SPEC §8: accepted by the baseline, shown only with --show-accepted.
        suppression: dict[str, str] = {"kind": "external", "status": "accepted"}
        justification = file.accepted[index]
        if justification:
            suppression["justification"] = justification
        result["suppressions"] = [suppression]
    return result


def _artifact(file: FileReport, report: Report) -> dict:
    uri, relative = report.uri(file)
    location: dict[str, object] = {"uri": uri}
    if relative:
        location["uriBaseId"] = SRCROOT
    artifact: dict[str, object] = {"location": location}
    if file.size is not None:
        artifact["length"] = file.size
    sha256 = (file.facts or {}).get("sha256")
    if sha256:
        artifact["hashes"] = {"sha-256": sha256}
    return artifact


def _capped(results: list[tuple[tuple, dict]]) -> tuple[list[dict], int]:
    """At most ``MAX_RESULTS``: new before accepted, the most severe first; kept in file order."""
    if len(results) <= MAX_RESULTS:
        return [result for _, result in results], 0
    ranked = sorted(range(len(results)), key=lambda k: (results[k][0], k))
    kept = sorted(ranked[:MAX_RESULTS])
    return [results[k][1] for k in kept], len(results) - MAX_RESULTS


def _invocation(report: Report) -> dict:
    """``executionSuccessful``, the command line and times, a notification per file not read."""
    provenance = escaped_text(report.provenance or {})  # a command line may name a non-UTF-8 file
    invocation: dict = {"executionSuccessful": True}
    if provenance:
        invocation["commandLine"] = provenance["command_line"]
        invocation["arguments"] = provenance["command"][1:]
        invocation["startTimeUtc"] = provenance["started"]
        invocation["endTimeUtc"] = provenance["finished"]
        invocation["workingDirectory"] = {"uri": Path(provenance["working_directory"]).as_uri().rstrip("/") + "/"}
    notes = []
    unreadable = {info.code for info in report.rules.values() if info.reports_unreadable}
    for file in report.files:
        if file.status is not None:  # not checked: a timeout, a memory cap, a crash, an avalint bug
            notes.append({
                "level": "error",
                "descriptor": {"id": file.status},
                "message": {"text": f"{file.file}: not checked ({file.status}): {file.status_detail}"},
                "locations": [{"physicalLocation": {"artifactLocation": _artifact(file, report)["location"]}}],
            })
            invocation["executionSuccessful"] = False
        elif file.size is None and file.path is not None:
            reasons = [d.message for d in file.diagnostics if d.code in unreadable]
            location = _artifact(file, report)["location"]
            notes.append({
                "level": "error",
                "message": {"text": reasons[0] if reasons else f"{file.file} could not be read"},
                "locations": [{"physicalLocation": {"artifactLocation": location}}],
            })
    if notes:
        invocation["toolExecutionNotifications"] = notes
    return invocation


def document(report: Report) -> dict:
    """The SARIF log as a dict (``render`` serializes it)."""
    rules = [_rule(info) for info in report.rules.values()]
    rule_index = {info.code: index for index, info in enumerate(report.rules.values())}
    artifacts, results = [], []
    for file in report.files:
        artifacts.append(_artifact(file, report))
        for index, d in enumerate(file.diagnostics):
            priority = (index in file.accepted, -d.severity.rank)
            results.append((priority, _result(d, index, file, len(artifacts) - 1, rule_index, report)))
    kept, omitted = _capped(results)
    driver = {
        "name": "avalint",
        "rules": rules,
    }
    if report.version:
        driver["version"] = report.version
        driver["semanticVersion"] = report.version
    run = {
        "tool": {"driver": driver},
        "originalUriBaseIds": {SRCROOT: {"uri": Path(report.cwd).as_uri().rstrip("/") + "/"}},
        "invocations": [_invocation(report)],
        "artifacts": artifacts,
        "results": kept,
        "columnKind": "unicodeCodePoints",
    }
    properties: dict[str, object] = {}
    if report.baseline is not None:
        properties.update(baseline=report.baseline, accepted=report.accepted, stale=report.stale)
    if omitted:
        # GitHub code scanning takes at most MAX_RESULTS results per run.
        properties.update(resultsOmitted=omitted, resultsLimit=MAX_RESULTS)
    if report.truncated:
        # --max-findings: each file lists at most that many findings; the others are only counted.
        properties.update(truncated=True, findingsOmitted=report.omitted_count(), maxFindings=report.max_findings)
    if properties:
        run["properties"] = properties
    return {"$schema": SCHEMA, "version": "2.1.0", "runs": [run]}


def render(report: Report) -> str:
    # Every text of the log (messages name files too) without lone surrogates: valid UTF-8.
    return json_text(escaped_text(document(report))) + "\n"

"""The ``junit`` format: JUnit XML, as Jenkins and GitLab test reports read it.

One ``testsuite`` named ``avalint``; each finding is a ``testcase`` whose
``classname`` is the file and whose ``failure`` carries the code, the severity
and the message; each file without findings is one passing ``testcase``
(``name="avalint"``), so a report lists every file checked. Accepted findings
(SPEC §8) are left out, or with ``--show-accepted`` are ``skipped`` test cases;
the suite's ``properties`` say how many the baseline accepted. Every test case has
a ``time``: the seconds its file's check took, shared evenly between the file's
cases; the suites' ``time`` is their sum. Findings ``--max-findings`` left out are
counted in the ``omitted`` property, not listed. Text that XML
cannot carry (control characters, unpaired surrogates of undecodable file
names) is escaped as the text format escapes it.
"""

from __future__ import annotations

import re
from xml.sax.saxutils import escape, quoteattr

from avalint.core.diagnostics import Diagnostic
from avalint.reporting.reporters import FileReport, Report, printable

# What XML 1.0 cannot carry and ``printable`` leaves as it is.
_NOT_XML = re.compile("[\ud800-\udfff\ufffe\uffff]")


def _clean(text: str) -> str:
    """``printable``'s escaping (controls, undecodable bytes of a name), then whatever else XML refuses."""
    return _NOT_XML.sub(lambda match: f"\\u{ord(match.group()):04x}", printable(text))


def _attribute(text: str) -> str:
    return quoteattr(_clean(text))


def _name(d: Diagnostic) -> str:
    where = [f"at 0x{d.offset:x}"] if d.offset is not None else []
    where += [d.pointer] if d.pointer else []
    return " ".join([d.code, d.rule, *where])


def _time(seconds: float) -> str:
    """Seconds as JUnit's ``time`` attribute writes them: a decimal number, to the millisecond."""
    return f"{seconds:.3f}"


def _cases(file: FileReport, path: str) -> list[str]:
    """The file's test cases; the time its check took is shared evenly between them (so the cases
    add up to the suite's time)."""
    time = _time((file.seconds or 0.0) / max(len(file.diagnostics), 1))
    if not file.diagnostics:
        return [f"    <testcase classname={_attribute(path)} name=\"avalint\" file={_attribute(path)} "
                f"time=\"{time}\"/>"]
    cases = []
    for index, d in enumerate(file.diagnostics):
        head = (f"    <testcase classname={_attribute(path)} name={_attribute(_name(d))} file={_attribute(path)} "
                f"time=\"{time}\">")
        if index in file.accepted:
            reason = file.accepted[index]
            message = "accepted by the baseline" + (f": {reason}" if reason else "")
            body = f"      <skipped message={_attribute(message)}/>"
        else:
            text = escape(_clean(f"{d.severity.value} {d.code} {d.rule}: {d.message}"))
            body = (f"      <failure type={_attribute(d.code)} message={_attribute(d.message)}>{text}"
                    "</failure>")
        cases += [head, body, "    </testcase>"]
    return cases


def render(report: Report) -> str:
    cases: list[str] = []
    tests = failures = skipped = 0
    for file in report.files:
        cases += _cases(file, report.relative_path(file))
        tests += max(len(file.diagnostics), 1)
        skipped += len(file.accepted)
        failures += len(file.diagnostics) - len(file.accepted)
    seconds = sum(file.seconds or 0.0 for file in report.files)
    counts = f'tests="{tests}" failures="{failures}" errors="0" skipped="{skipped}" time="{_time(seconds)}"'
    properties = []
    values = {}
    if report.baseline is not None:
        values = {"baseline": report.baseline, "accepted": str(report.accepted), "stale": str(report.stale)}
    if report.truncated:
        values.update(truncated="true", omitted=str(report.omitted_count()), max_findings=str(report.max_findings))
    if values:
        properties = ["    <properties>"]
        properties += [f"      <property name=\"{key}\" value={_attribute(value)}/>" for key, value in values.items()]
        properties += ["    </properties>"]
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<testsuites name="avalint" {counts}>',
        f'  <testsuite name="avalint" {counts}>',
        *properties,
        *cases,
        "  </testsuite>",
        "</testsuites>",
    ]
    return "\n".join(lines) + "\n"

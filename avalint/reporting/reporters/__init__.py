"""Reporters: diagnostics in, text out (SPEC §4 output formats).

Every format is a function ``render(report: Report) -> str`` in one module of
this package; ``FORMATS`` declares each ``--output-format`` (its function
and properties) and ``render`` looks it up, importing only the module it needs. No reporter checks
anything or reads a file: what they show comes in the ``Report`` — the
diagnostics of every file, its size, the bytes around the findings the text
format dumps (``Excerpt``), and the rules' metadata.
"""

from __future__ import annotations

import importlib
import os
import re
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import TYPE_CHECKING, Any

from avalint.core.diagnostics import Diagnostic, Keep, Severity, Tally, merge_tallies
from avalint.core.wording import plural

if TYPE_CHECKING:
    from avalint.analysis.registry import RuleEntry

@dataclass(frozen=True)
class OutputFormat:
    """An ``--output-format``: the function that writes it and what it needs and shows.

    The one declaration of the formats: the command line's choices, the
    configuration's check of ``output-format``, and every question a run asks of
    a format (does it take ``--statistics``, dump bytes, hash the file, …) read
    this table, never a list of names of their own.
    """

    name: str
    module: str
    function: str = "render"
    machine: bool = True  # read by a program: no progress bar on the terminal it is printed to
    statistics: bool = False  # can show --statistics (counts per code) instead of the findings
    excerpts: bool = False  # dumps the bytes around the findings (read where the file's data is)
    pictures: bool = False  # draws the files with findings (thumbnails)
    provenance: bool = False  # carries the run's provenance (command line, times, hashes, configuration)
    summaries: bool = False  # with provenance, each file's ``info`` summary too
    color: bool = False  # colored on a terminal (honours --color, NO_COLOR, FORCE_COLOR)
    summary_on_stderr: bool = False  # no room for a summary: what the baseline accepted goes to standard error
    # Findings shown in full per code and file (the rest are counted), or None: every one.
    shown_per_code: int | None = None
    # The function of ``module`` that yields the output in pieces, a finding at a time (``pieces``), or None.
    streamed: str | None = None

    @property
    def hashed(self) -> bool:
        """Gives or compares the SHA-256 of the bytes checked (it states the hash, or reads the file again).

        Excerpts are compared with it too, wherever they are read (``check_data``)."""
        return self.provenance or self.pictures


# Text output shows at most this many findings of one rule in one file (flood
# control); machine formats keep every finding.
FLOOD_LIMIT = 20

_MODULE = "avalint.reporting.reporters."
# The output formats, by name, in the order the help lists them.
FORMATS: dict[str, OutputFormat] = {
    entry.name: entry
    for entry in (
        OutputFormat("text", _MODULE + "text", machine=False, statistics=True, excerpts=True, color=True,
                     shown_per_code=FLOOD_LIMIT),
        OutputFormat("concise", _MODULE + "concise", machine=False, statistics=True, color=True,
                     streamed="pieces"),
        OutputFormat("json", _MODULE + "json", statistics=True, summary_on_stderr=True, streamed="pieces"),
        OutputFormat("json-lines", _MODULE + "json", "render_lines", statistics=True, summary_on_stderr=True,
                     streamed="pieces_lines"),
        OutputFormat("sarif", _MODULE + "sarif", provenance=True),
        OutputFormat("github", _MODULE + "github"),
        OutputFormat("html", _MODULE + "html", machine=False, excerpts=True, pictures=True),
        OutputFormat("junit", _MODULE + "junit"),
        OutputFormat("gitlab", _MODULE + "gitlab", summary_on_stderr=True),
        OutputFormat("rdjson", _MODULE + "rdjson", summary_on_stderr=True),
        OutputFormat("report", _MODULE + "report", provenance=True, summaries=True),
    )
}
# Views of the table, by property.
MACHINE_FORMATS = frozenset(name for name, entry in FORMATS.items() if entry.machine)
# sarif and github exist to carry findings to code scanning and annotations: no --statistics there.
STATISTICS_FORMATS = tuple(name for name, entry in FORMATS.items() if entry.statistics)
PROVENANCE_FORMATS = frozenset(name for name, entry in FORMATS.items() if entry.provenance)
SUMMARY_ON_STDERR = frozenset(name for name, entry in FORMATS.items() if entry.summary_on_stderr)

# Bytes per hex-dump row, and the most rows dumped for one finding.
DUMP_WIDTH = 16
DUMP_ROWS = 2


@dataclass(frozen=True)
class Excerpt:
    """Bytes of a file around a finding: ``data`` starts at file offset ``start``."""

    start: int
    data: bytes


@dataclass(frozen=True)
class RuleInfo:
    """What reporters say about a rule (from the registry, as data)."""

    code: str
    name: str
    severity: Severity
    fix: str | None
    summary: str
    doc: str = ""
    fix_summary: str | None = None
    default_enabled: bool = True
    options: dict[str, Any] = field(default_factory=dict, compare=False)
    reports_unreadable: bool = False  # the rule that says why a path could not be read

    @classmethod
    def of(cls, entry: RuleEntry) -> RuleInfo:
        """The metadata of a registry entry."""
        rule = entry.rule
        return cls(
            code=rule.code,
            name=rule.name,
            severity=rule.severity,
            fix=None if rule.fix_applicability is None else rule.fix_applicability.value,
            summary=rule.summary,
            doc=entry.doc,
            fix_summary=rule.fix_summary,
            default_enabled=rule.default_enabled,
            options=rule.option_defaults(),
            reports_unreadable=rule.reports_unreadable,
        )

    def to_dict(self) -> dict[str, Any]:
        """The rule as data: a row of ``rules --json``."""
        return {
            "code": self.code,
            "name": self.name,
            "severity": self.severity.value,
            "fix": self.fix,
            "default_enabled": self.default_enabled,
            "summary": self.summary,
            "fix_summary": self.fix_summary if self.fix is not None else None,
            "options": self.options,
        }

    @property
    def description(self) -> str:
        """The rule's "What it checks" section, as one paragraph (its summary without one)."""
        lines, inside = [], False
        for line in self.doc.splitlines():
            if line.strip() == "What it checks":
                inside = True
                continue
            if inside and line and not line[0].isspace():
                break
            if inside:
                lines.append(line.strip())
        text = " ".join(part for part in lines if part)
        return text or self.summary


_TEXTURE_POINTER = re.compile(r"^/patches/(\d+)/texture(?:/|$)")


def texture_findings(diagnostics: list[Diagnostic]) -> dict[int, list[Diagnostic]]:
    """The findings about each patch's texture, by the patch their pointer names."""
    found: dict[int, list[Diagnostic]] = {}
    for d in diagnostics:
        match = _TEXTURE_POINTER.match(d.pointer)
        if match:
            found.setdefault(int(match.group(1)), []).append(d)
    return found


@dataclass(frozen=True)
class Thumbnails:
    """PNG bytes of a file's render with its findings marked, and of its textures with findings
    (patch -> PNG, None when the texture is never decoded); ``notes`` what the render left out."""

    model: bytes
    textures: dict[int, bytes | None] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


@dataclass
class FileReport:
    """One input: its name as shown, its path (None for standard input), size and findings."""

    file: str
    path: str | None
    size: int | None
    diagnostics: list[Diagnostic]
    excerpts: dict[int, Excerpt] = field(default_factory=dict)  # index in diagnostics -> bytes
    # index in diagnostics -> the baseline entry's reason, for accepted findings shown (--show-accepted)
    accepted: dict[int, str | None] = field(default_factory=dict)
    fingerprints: list[str] | None = None  # one per diagnostic, as the baseline matched them
    facts: dict | None = None  # provenance (sha256, info summary, rules run and skipped), for report and sarif
    thumbnails: Thumbnails | None = None  # pictures for the html format, made where the file was read
    # Why the file was not checked (avalint.workspace.isolation.STATUSES: error, timeout, memory, crashed), or None.
    status: str | None = None
    status_detail: str = ""
    status_traceback: str = ""  # for --verbose, when the status is an internal error
    changed: bool = False  # the file's bytes changed after the check: no excerpts, rather than other bytes
    # The SHA-256 of the bytes checked, taken as they were read (for the formats that read the file again
    # or give its hash); a later reading of the file is used only when it hashes the same.
    sha256: str | None = None
    # Findings counted but not held (beyond --max-findings, or what the format shows of a code).
    omitted: tuple[Tally, ...] = ()
    seconds: float | None = None  # how long its check took (JUnit's ``time``)

    @property
    def omitted_count(self) -> int:
        return sum(tally.count for tally in self.omitted)

    def fingerprint_list(self) -> list[str]:
        """Each finding's fingerprint (SPEC §8), unique within the file."""
        if self.fingerprints is None:
            # Imported here for start-up time: only this path needs it.
            from avalint.reporting.fingerprint import fingerprints

            self.fingerprints = fingerprints(self.diagnostics)
        return self.fingerprints

    @property
    def new(self) -> list[Diagnostic]:
        """The findings the baseline does not accept."""
        if not self.accepted:
            return self.diagnostics
        return [d for index, d in enumerate(self.diagnostics) if index not in self.accepted]


@dataclass
class Report:
    files: list[FileReport]
    rules: dict[str, RuleInfo]
    color: bool = False
    quiet: int = 0
    statistics: bool = False
    unsafe_fixes: bool = False
    fail_on: Severity = Severity.ERROR
    cwd: str = field(default_factory=os.getcwd)
    version: str = ""
    width: int = 100
    selected: tuple[str, ...] = ()
    baseline: str | None = None  # the baseline file used, as shown (SPEC §8)
    accepted: int = 0  # findings the baseline accepted, shown or not
    stale: int = 0  # baseline entries that matched nothing
    show_accepted: bool = False
    provenance: dict | None = None  # command line, times, resolved configuration (report and sarif)
    max_findings: int | None = None  # --max-findings: findings held per file, the rest counted

    @property
    def omitted(self) -> Iterator[Tally]:
        """The findings counted but not held, by file, code and kind (never accepted ones: a run with a
        baseline holds every finding to match it)."""
        for file in self.files:
            yield from file.omitted

    def omitted_count(self) -> int:
        return sum(file.omitted_count for file in self.files)

    @property
    def truncated(self) -> bool:
        """Some findings were left out by ``--max-findings``: the report lists fewer than it counts."""
        return self.max_findings is not None and any(file.omitted for file in self.files)

    def judged(self) -> Iterator[Diagnostic | Tally]:
        """What the exit status is judged on: the new findings, held or counted (each has ``file`` and
        ``severity``)."""
        yield from self.new_diagnostics
        yield from self.omitted

    @property
    def diagnostics(self) -> Iterator[Diagnostic]:
        for file in self.files:
            yield from file.diagnostics

    @property
    def new_diagnostics(self) -> Iterator[Diagnostic]:
        for file in self.files:
            yield from file.new

    def count(self) -> int:
        """The findings reported as new (accepted ones shown with --show-accepted do not count)."""
        return sum(len(file.new) + file.omitted_count for file in self.files)

    def by_severity(self) -> Counter:
        levels = Counter(d.severity for d in self.new_diagnostics)
        for tally in self.omitted:
            levels[tally.severity] += tally.count
        return levels

    def statistics_rows(self) -> list[dict]:
        """One row per code found: code, rule name, severity, count, and its fixes.

        ``fixable`` counts what ``avalint fix`` repairs in this run (the safe
        fixes, and the unsafe ones too with ``--unsafe-fixes``), as the summary
        line does; ``safe_fixes`` and ``unsafe_fixes`` count each kind.
        """
        counts: Counter = Counter()
        fixes: Counter = Counter()
        first: dict[str, Diagnostic | Tally] = {}
        for d in self.diagnostics:
            counts[d.code] += 1
            first.setdefault(d.code, d)
            if d.fix is not None:
                fixes[d.code, d.fix.applicability.value] += 1
        for tally in self.omitted:
            counts[tally.code] += tally.count
            first.setdefault(tally.code, tally)
            if tally.fix is not None:
                fixes[tally.code, tally.fix.value] += tally.count
        return [
            {
                "code": code,
                "rule": first[code].rule,
                "severity": first[code].severity.value,
                "count": count,
                "fixable": fixes[code, "safe"] + (fixes[code, "unsafe"] if self.unsafe_fixes else 0),
                "safe_fixes": fixes[code, "safe"],
                "unsafe_fixes": fixes[code, "unsafe"],
            }
            for code, count in sorted(counts.items(), key=lambda item: (-item[1], item[0]))
        ]

    def uri(self, file: FileReport) -> tuple[str, bool]:
        """(URI, relative?) of a file: relative to the working directory when it lies below it."""
        # Imported here for start-up time: only this path needs it.
        from urllib.parse import quote

        if file.path is None:
            return quote(os.fsencode(file.file.replace(os.sep, "/"))), True
        relative = self._below_cwd(file.path)
        if relative is None:
            return Path(os.path.abspath(file.path)).as_uri(), False
        # The name's bytes, percent-encoded: lossless whatever they are (Path.as_uri does the same).
        return quote(os.fsencode(PurePosixPath(*Path(relative).parts).as_posix())), True

    def relative_path(self, file: FileReport) -> str:
        """The file's path as ``/``-separated text relative to the working directory, when it can be."""
        if file.path is None:
            return file.file
        relative = self._below_cwd(file.path)
        return Path(os.path.abspath(file.path) if relative is None else relative).as_posix()

    def _below_cwd(self, path: str) -> str | None:
        """``path`` relative to the working directory when it lies below it, else None."""
        absolute = os.path.abspath(path)
        if not _same_drive(absolute, self.cwd):
            return None
        relative = os.path.relpath(absolute, self.cwd)
        if relative == ".." or relative.startswith(".." + os.sep):
            return None
        return relative


def _same_drive(a: str, b: str) -> bool:
    return os.path.splitdrive(a)[0].lower() == os.path.splitdrive(b)[0].lower()


def excerpts_for(diagnostics: Iterable[Diagnostic], data: bytes, limit: int = FLOOD_LIMIT) -> dict[int, Excerpt]:
    """The bytes the text format dumps, for the first ``limit`` findings of each rule.

    Computed where the file's data already is (a worker process), so only the
    few bytes shown travel back, never the file.
    """
    seen: Counter = Counter()
    found = {}
    for index, d in enumerate(diagnostics):
        seen[d.code] += 1
        if seen[d.code] > limit or d.offset is None:
            continue
        start = d.offset - d.offset % DUMP_WIDTH
        found[index] = Excerpt(start, bytes(data[start : start + DUMP_WIDTH * DUMP_ROWS]))
    return found


def cap_files(files: list[FileReport], max_findings: int) -> None:
    """``--max-findings`` after the fact, for a run that held every finding (to match a baseline): each
    file lists its first ``max_findings`` and counts the rest (accepted ones shown are not counted)."""
    for file in files:
        if len(file.diagnostics) <= max_findings:
            continue
        left = [(index, d) for index, d in enumerate(file.diagnostics)][max_findings:]
        counted = Counter(
            (d.file, d.code, d.rule, d.severity, None if d.fix is None else d.fix.applicability)
            for index, d in left if index not in file.accepted
        )
        tallies = [Tally(*key, count) for key, count in counted.items()]
        file.omitted = tuple(merge_tallies([*file.omitted, *tallies]))
        file.diagnostics = file.diagnostics[:max_findings]
        file.excerpts = {index: excerpt for index, excerpt in file.excerpts.items() if index < max_findings}
        file.accepted = {index: reason for index, reason in file.accepted.items() if index < max_findings}
        if file.fingerprints is not None:
            file.fingerprints = file.fingerprints[:max_findings]


def keep_for(
    output_format: str, *, statistics: bool = False, silent: bool = False, max_findings: int | None = None,
    every: bool = False,
) -> Keep | None:
    """Which findings of a file a run must hold in full to write ``output_format``; the rest are counted.

    ``silent``: nothing is printed (``-qq`` to standard output); ``--statistics``
    shows counts only; ``text`` shows ``FLOOD_LIMIT`` of a code in a file;
    ``max_findings`` caps every format (per file). ``every``: a run that needs
    them all whatever it shows (a baseline matches every finding).
    """
    if every:
        return None
    per_code = 0 if silent or statistics else FORMATS[output_format].shown_per_code
    if per_code is None and max_findings is None:
        return None
    return Keep(per_code=per_code, per_file=max_findings)


def render(output_format: str, report: Report) -> str:
    entry = FORMATS[output_format]
    return getattr(importlib.import_module(entry.module), entry.function)(report)


# Text handed on at a time by ``pieces``: few writes, never the whole of a large output at once.
PIECE = 1 << 16


def pieces(output_format: str, report: Report) -> Iterator[str]:
    """The output as ``render`` writes it, in pieces of about ``PIECE`` characters: a format that
    can (``OutputFormat.streamed``) makes it a finding at a time, so a report of millions of findings
    is never held whole as text."""
    entry = FORMATS[output_format]
    if entry.streamed is None:
        yield render(output_format, report)
        return
    parts: list[str] = []
    held = 0
    for part in getattr(importlib.import_module(entry.module), entry.streamed)(report):
        parts.append(part)
        held += len(part)
        if held >= PIECE:
            yield "".join(parts)
            parts, held = [], 0
    if parts:
        yield "".join(parts)


def summary_line(report: Report) -> str:
    """The closing line of the human formats: the findings, then what the baseline accepted.

    Without files, only the baseline's note: ``check`` warns of no file on standard error.
    """
    if not report.files:
        return baseline_note(report)
    return findings_line(report) + status_note(report, " ") + baseline_note(report, " ")


def status_note(report: Report, lead: str = "") -> str:
    """How many files could not be checked, and why: "1 file could not be checked: timeout"."""
    statuses = Counter(file.status for file in report.files if file.status is not None)
    if not statuses:
        return ""
    total = sum(statuses.values())
    why = ", ".join(status if total == 1 else f"{count} {status}" for status, count in sorted(statuses.items()))
    return f"{lead}{plural(total, 'file')} could not be checked: {why}."


def baseline_note(report: Report, lead: str = "") -> str:
    """What the baseline accepted and which of its entries are stale (SPEC §8), or nothing."""
    if report.baseline is None or not (report.accepted or report.stale):
        return ""
    parts = []
    if report.accepted:
        shown = "shown as accepted" if report.show_accepted else "not shown (--show-accepted shows them)"
        parts.append(f"{plural(report.accepted, 'finding')} accepted by {report.baseline}, {shown}.")
    if report.stale == 1:
        parts.append("1 baseline entry is stale (its finding is gone): `avalint check --prune-baseline` removes it.")
    elif report.stale:
        parts.append(
            f"{report.stale} baseline entries are stale (their findings are gone): "
            "`avalint check --prune-baseline` removes them."
        )
    return lead + " ".join(parts)


def findings_line(report: Report) -> str:
    """Counts by severity, files, and what ``fix`` can do."""
    files = sum(1 for file in report.files if file.status is None)
    total = report.count()
    if total == 0 and files < len(report.files):
        return f"No findings in the {plural(files, 'file')} checked."
    if total == 0:
        return f"All checks passed ({plural(files, 'file')} checked)."
    levels = report.by_severity()
    order = (Severity.ERROR, Severity.WARNING, Severity.INFO)
    parts = [plural(levels[level], level.value) for level in order if levels[level]]
    with_findings = sum(1 for file in report.files if file.new or file.omitted)
    line = f"Found {plural(total, 'finding')} ({', '.join(parts)}) in {with_findings} of {plural(files, 'file')}."
    return line + fixable_note(report.diagnostics, report.unsafe_fixes, report.omitted) + omitted_note(report, " ")


def omitted_note(report: Report, lead: str = "") -> str:
    """What ``--max-findings`` left out, or nothing."""
    if not report.truncated:
        return ""
    left_out = report.omitted_count()
    return (f"{lead}{plural(left_out, 'finding')} counted but not listed "
            f"(--max-findings {report.max_findings} per file): the report is truncated.")


def fixable_note(diagnostics: Iterable[Diagnostic], unsafe_fixes: bool, omitted: Iterable[Tally] = ()) -> str:
    """How many findings ``avalint fix`` repairs, by kind of fix (empty when none).

    ``fix`` counts what it held back the same way (findings with an unsafe fix).
    """
    kinds = Counter(d.fix.applicability.value for d in diagnostics if d.fix is not None)
    for tally in omitted:
        if tally.fix is not None:
            kinds[tally.fix.value] += tally.count
    safe, unsafe = kinds["safe"], kinds["unsafe"]
    if unsafe_fixes and safe + unsafe:
        return f" {safe + unsafe} fixable with `avalint fix --unsafe-fixes`."
    if safe and unsafe:
        return f" {safe} fixable with `avalint fix` (safe fixes); {unsafe} more with `avalint fix --unsafe-fixes`."
    if safe:
        return f" {safe} fixable with `avalint fix`."
    if unsafe:
        return f" {unsafe} fixable with `avalint fix --unsafe-fixes`."
    return ""


_ESCAPED = {
    # C0 and C1 controls (ESC starts terminal sequences), as \xNN
    **{i: f"\\x{i:02x}" for i in (*range(0x20), *range(0x7F, 0xA0))},
    # bidirectional formatting (U+202E turns "cod.exe" around) and other invisible marks, as \uNNNN
    **{
        i: f"\\u{i:04x}"
        for i in (0x061C, *range(0x200B, 0x2010), *range(0x202A, 0x202F), *range(0x2066, 0x206A), 0xFEFF)
    },
    # a file name's bytes that are not UTF-8 (os.fsdecode makes them U+DC80-U+DCFF), as the bytes \xNN
    **{i: f"\\x{i - 0xDC00:02x}" for i in range(0xDC80, 0xDD00)},
    # any other lone surrogate, which no output encoding takes
    **{i: f"\\u{i:04x}" for i in (*range(0xD800, 0xDC80), *range(0xDD00, 0xE000))},
}


def printable(text: str) -> str:
    """``text`` safe to show: controls, invisible bidirectional marks and undecodable bytes escaped.

    The one escaping of every human format (text, concise, github, ``info``,
    ``fix``'s notes): a file name can neither drive the terminal or the CI log
    nor fail the output's encoding, and it reads back as the bytes it is.
    """
    return text.translate(_ESCAPED)


# Lone surrogates only (a file name's undecodable bytes and the like): what no UTF-8 document can carry.
_SURROGATES = {i: _ESCAPED[i] for i in range(0xD800, 0xE000)}


def spelled(name: str) -> dict[str, str]:
    """A file name as the JSON formats write it: ``{"file": …}``, and ``"path_bytes"`` when needed.

    A name whose bytes are not UTF-8 (``os.fsdecode`` makes them lone surrogates,
    which no UTF-8 document can hold) is spelled as the text formats spell it
    (``bad\\xff.ava``), and its bytes are kept as hex in ``path_bytes``, since
    that spelling can also be a name of its own. Every other name is as it is.
    """
    escaped = name.translate(_SURROGATES)
    if escaped == name:
        return {"file": name}
    return {"file": escaped, "path_bytes": os.fsencode(name).hex()}


def escaped_text(value: Any) -> Any:
    """``value`` (text, or lists and mappings of it) with lone surrogates spelled as ``spelled`` spells
    them: for what names a file besides its path (a command line), in a UTF-8 document."""
    if isinstance(value, str):
        return value.translate(_SURROGATES)
    if isinstance(value, dict):
        return {escaped_text(key): escaped_text(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [escaped_text(item) for item in value]
    return value


def diagnostic_object(d: Diagnostic) -> dict[str, Any]:
    """A finding's SPEC §3 object as the JSON formats write it (its file name ``spelled``)."""
    entry = d.to_dict()
    entry.update(spelled(d.file))
    entry["message"] = d.message.translate(_SURROGATES)  # AVA100's names the path it could not read
    return entry

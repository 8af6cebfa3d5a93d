"""The baseline: findings a project has accepted, so that a run fails only on new ones (SPEC §8).

A JSON file, ``avalint-baseline.json`` in the project root by default, kept in
version control; one entry per accepted finding, sorted (file, code,
fingerprint), one entry a line::

    {
      "avalint-baseline": 1,
      "entries": [
        {"file": "models/robot.ava", "code": "AVA205", "fingerprint": "3f2a…", "reason": "legacy rig"}
      ]
    }

``file`` is relative to the baseline's directory with ``/`` (a file outside it,
or standard input, as reports show it); ``fingerprint`` is the one SARIF
carries (``avalint.reporting.fingerprint``, scheme ``avalint/v2`` for format 1);
``reason`` is written by a person and survives every rewrite.

Matching is per file and code, the entries a multiset: a finding whose
fingerprint matches an unused entry is accepted; the findings left over are
accepted in file order up to the number of entries left over (a fix elsewhere
in the file renumbered them, SPEC §8), when the file shows such a fix (some
code has entries left over beyond its findings left over: only a fix renumbers).
So welding vertices keeps the file's other findings accepted, while a finding
that replaces a fixed one of its code one for one is new. Entries that matched
nothing are stale. Only the (file, code) pairs a run checked take part: a run
over some files or some rules leaves every other entry as it is.

Data in, data out: nothing here prints or reads options; a file that is not a
valid baseline is a ``BaselineError`` naming the file and the entry.
"""

from __future__ import annotations

import json
import os
import re
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from avalint.analysis.registry import decode_stops, rules, unreadable_rule
from avalint.core.diagnostics import Diagnostic
from avalint.core.errors import Error
from avalint.reporting.fingerprint import fingerprints

if TYPE_CHECKING:
    from avalint.reporting.reporters import FileReport

FORMAT = 1
NAME = "avalint-baseline.json"
TAG = "avalint-baseline"
ENTRY_KEYS = ("file", "code", "fingerprint", "reason")
_CODE = re.compile(r"AVA\d{3}\Z")
_FINGERPRINT = re.compile(r"[0-9a-f]{64}\Z")


class BaselineError(Error, ValueError):
    """A baseline file avalint cannot use (exit status 2)."""


@dataclass(frozen=True, order=True)
class Entry:
    file: str
    code: str
    fingerprint: str
    reason: str | None = None

    def to_dict(self) -> dict:
        entry = {"file": self.file, "code": self.code, "fingerprint": self.fingerprint}
        if self.reason is not None:
            entry["reason"] = self.reason
        return entry


def _sort_key(entry: Entry) -> tuple:
    return (entry.file, entry.code, entry.fingerprint, entry.reason or "")


@dataclass
class Baseline:
    """A baseline file: where it is, whether it exists, and its entries in file order."""

    path: Path
    entries: list[Entry] = field(default_factory=list)
    exists: bool = False

    @property
    def directory(self) -> Path:
        return self.path.parent

    def file_key(self, display: str, path: str | None) -> str:
        """How an entry names a file: relative to the baseline's directory, else as reports show it."""
        if path is None:
            return display.replace(os.sep, "/")
        absolute = Path(os.path.abspath(path))
        try:
            return absolute.relative_to(self.directory).as_posix()
        except ValueError:
            return display.replace(os.sep, "/")

    def local_path(self, key: str) -> Path | None:
        """The file an entry names, when its name is relative to the baseline's directory."""
        if key.startswith("../") or key == "-" or "://" in key or "!" in key or os.path.isabs(key):
            return None
        return self.directory / key


def locate(option: str | None, configured: Path | None, root: Path) -> tuple[Path, bool]:
    """The baseline file of a run (``--baseline``, then ``baseline = …``, then the default)
    and whether it must exist: one named on the command line must."""
    if option is not None:
        return Path(os.path.abspath(option)), True
    return (configured if configured is not None else root / NAME), False


def load(path: Path, required: bool = False) -> Baseline:
    """Read and validate a baseline; a missing one is empty unless it was named (``required``)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.reading import read_regular

    try:
        text = read_regular(path)[0].decode("utf-8")  # a FIFO or a device in a repository never blocks a run
    except FileNotFoundError:
        if required:
            raise BaselineError(
                f"{path}: no such baseline file; `avalint check --write-baseline` creates it"
            ) from None
        return Baseline(path)
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) else "not UTF-8"
        raise BaselineError(f"{path}: cannot read the baseline: {reason or error}") from None
    return Baseline(path, parse(text, path), exists=True)


def parse(text: str, path: Path | str) -> list[Entry]:
    try:
        document = json.loads(text)
    except ValueError as error:
        raise BaselineError(f"{path}: not valid JSON: {error}") from None
    except RecursionError:
        # The parser recurses per level (bounded by the interpreter's limit): a baseline is three deep.
        raise BaselineError(f"{path}: invalid baseline: arrays or objects nested too deeply") from None
    if not isinstance(document, dict) or document.get(TAG) != FORMAT:
        raise BaselineError(f'{path}: not an avalint baseline: expected an object with "{TAG}": {FORMAT}')
    unknown = sorted(set(document) - {TAG, "entries"})
    if unknown:
        raise BaselineError(f"{path}: unknown key {unknown[0]!r}; a baseline has {TAG!r} and 'entries'")
    entries = document.get("entries")
    if not isinstance(entries, list):
        raise BaselineError(f"{path}: 'entries' must be a list of entries")
    return [_entry(value, index, path) for index, value in enumerate(entries)]


def _entry(value: object, index: int, path: Path | str) -> Entry:
    def fail(problem: str) -> BaselineError:
        return BaselineError(f"{path}: entry {index + 1}: {problem}")

    if not isinstance(value, dict):
        raise fail(f"must be an object with {', '.join(ENTRY_KEYS[:3])} (and reason), not {type(value).__name__}")
    unknown = sorted(set(value) - set(ENTRY_KEYS))
    if unknown:
        raise fail(f"unknown key {unknown[0]!r}; an entry has {', '.join(ENTRY_KEYS)}")
    for key in ENTRY_KEYS[:3]:
        if not isinstance(value.get(key), str) or not value[key]:
            raise fail(f"{key!r} must be a non-empty string")
    if not _CODE.match(value["code"]):
        raise fail(f"'code' {value['code']!r} is not a rule code like AVA205")
    if not _FINGERPRINT.match(value["fingerprint"]):
        raise fail(f"'fingerprint' {value['fingerprint']!r} is not 64 lowercase hex digits")
    reason = value.get("reason")
    if reason is not None and not isinstance(reason, str):
        raise fail("'reason' must be a string")
    return Entry(value["file"], value["code"], value["fingerprint"], reason)


def dumps(entries: Iterable[Entry]) -> str:
    """The baseline text: sorted entries, one a line, so it diffs and merges cleanly."""
    lines = [json.dumps(entry.to_dict(), ensure_ascii=False) for entry in sorted(entries, key=_sort_key)]
    body = "".join(f"    {line}{',' if k < len(lines) - 1 else ''}\n" for k, line in enumerate(lines))
    return f'{{\n  "{TAG}": {FORMAT},\n  "entries": [\n{body}  ]\n}}\n'


def write(path: Path, entries: Iterable[Entry]) -> None:
    """Write the baseline atomically (``avalint.core.writing.WriteError`` when it cannot be)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import check_link, write_atomic

    check_link(path, os.path.realpath(path.parent))  # a repository's link never leads the write out of it
    write_atomic(path, dumps(entries).encode("utf-8"))


# -- matching ---------------------------------------------------------------------


@dataclass(frozen=True)
class Checked:
    """One file of a run: its entry name, its findings in file order, the codes the run checked in it."""

    key: str
    diagnostics: Sequence[Diagnostic]
    codes: frozenset[str]


@dataclass
class FileMatch:
    """The outcome for one checked file: each finding's fingerprint and, if accepted, its entry."""

    fingerprints: list[str]
    accepted: dict[int, Entry]  # index in the file's diagnostics -> the entry that accepts it


@dataclass
class Match:
    files: list[FileMatch]
    stale: list[Entry]
    untouched: list[Entry]  # the entries of (file, code) pairs the run did not check

    @property
    def accepted(self) -> int:
        return sum(len(file.accepted) for file in self.files)

    def rewritten(self, checked: Sequence[Checked]) -> list[Entry]:
        """``--write-baseline``: every current finding of the checked pairs, reasons kept, the rest as it was."""
        entries = list(self.untouched)
        for file, outcome in zip(checked, self.files, strict=False):
            for index, d in enumerate(file.diagnostics):
                old = outcome.accepted.get(index)
                entries.append(Entry(file.key, d.code, outcome.fingerprints[index], old.reason if old else None))
        return entries

    def pruned(self) -> list[Entry]:
        """``--prune-baseline``: the entries without the stale ones; nothing added."""
        kept = list(self.untouched)
        for outcome in self.files:
            kept.extend(outcome.accepted.values())
        return kept


def match(baseline: Baseline, checked: Sequence[Checked]) -> Match:
    """Match a run's findings against the baseline (SPEC §8)."""
    pairs: dict[tuple[str, str], list[Entry]] = defaultdict(list)
    for entry in baseline.entries:
        pairs[(entry.file, entry.code)].append(entry)
    files, stale, seen = [], [], set()
    for file in checked:
        prints = fingerprints(file.diagnostics)
        accepted: dict[int, Entry] = {}
        leftovers: dict[str, tuple[list[int], list[Entry]]] = {}
        for code in sorted(file.codes):
            entries = pairs.get((file.key, code))
            if entries:
                seen.add((file.key, code))
                leftovers[code] = _by_fingerprint(file.diagnostics, prints, code, entries, accepted)
        # Then by count, in file order, where the file shows a fix (a code with fewer findings
        # than entries): only a fix renumbers what the pointers name. A finding that takes the
        # place of a fixed one of its code, one for one, is new.
        renumbered = any(len(spare) > len(left) for left, spare in leftovers.values())
        for left, spare in leftovers.values():
            paired = min(len(left), len(spare)) if renumbered else 0
            accepted.update(zip(left[:paired], spare[:paired], strict=False))
            stale.extend(spare[paired:])
        files.append(FileMatch(prints, accepted))
    untouched = [entry for key, entries in pairs.items() if key not in seen for entry in entries]
    return Match(files, sorted(stale, key=_sort_key), untouched)


def _by_fingerprint(
    diagnostics: Sequence[Diagnostic], prints: Sequence[str], code: str, entries: list[Entry],
    accepted: dict[int, Entry],
) -> tuple[list[int], list[Entry]]:
    """Accept one code's findings of a file whose fingerprint has an unused entry.

    Returns the findings left over (indices, in file order) and the entries left over (in
    the baseline's order).
    """
    unused: dict[str, list[int]] = defaultdict(list)  # fingerprint -> positions in entries
    for position, entry in enumerate(entries):
        unused[entry.fingerprint].append(position)
    left = []
    for index, d in enumerate(diagnostics):
        if d.code != code:
            continue
        positions = unused.get(prints[index])
        if positions:
            accepted[index] = entries[positions.pop(0)]
        else:
            left.append(index)
    spare = [entries[position] for position in sorted(p for ps in unused.values() for p in ps)]
    return left, spare


def vanished(baseline: Baseline, checked_keys: set[str], scopes: Iterable[str], codes: frozenset[str]) -> list[Checked]:
    """Files the baseline names that no longer exist below the paths a run was given: their entries are stale."""
    roots = [Path(os.path.abspath(scope)) for scope in scopes if scope != "-"]
    found = []
    for key in sorted({entry.file for entry in baseline.entries} - checked_keys):
        local = baseline.local_path(key)
        if local is None or local.exists() or not any(_below(local, root) for root in roots):
            continue
        found.append(Checked(key, (), codes))
    return found


def _below(path: Path, root: Path) -> bool:
    return path == root or root in path.parents


# -- a run's use of the baseline ----------------------------------------------------


@dataclass(frozen=True)
class Choice:
    """The baseline options of a command line (``--baseline FILE`` … ``--show-accepted``)."""

    path: str | None = None
    disabled: bool = False
    write: bool = False
    prune: bool = False
    show_accepted: bool = False


def open_for(configured: Path | None, project_root: Path, choice: Choice) -> Baseline | None:
    """The baseline a run uses (None with ``--no-baseline``); ``BaselineError`` when it is not valid.

    ``configured`` is the configuration's ``baseline`` setting, relative to ``project_root``.
    The configured file counts only when it exists (a configuration may name it
    before ``--write-baseline`` creates it); one named by ``--baseline`` must
    exist unless it is being written.
    """
    if choice.disabled:
        if choice.write or choice.prune:
            flag = "--write-baseline" if choice.write else "--prune-baseline"
            raise BaselineError(f"{flag} writes the baseline, but --no-baseline turns it off: use one or the other")
        return None
    if choice.write and choice.prune:
        raise BaselineError(
            "--write-baseline records every finding, --prune-baseline only drops stale entries: use one"
        )
    path, named = locate(choice.path, configured, project_root)
    return load(path, required=named and not choice.write)


def checked_codes(report: FileReport, selected: frozenset[str]) -> frozenset[str]:
    """The codes a run really checked in one file (``avalint.reporting.reporters.FileReport``).

    An unreadable file was checked for AVA100 only, unless it no longer exists
    (then every entry of it is stale); where decoding stopped early the rules
    that need the whole file did not run.
    """
    if report.size is None:
        if report.path is not None and not os.path.lexists(report.path):
            return selected
        return selected & {unreadable_rule().code}
    if decode_stops().isdisjoint(d.code for d in report.diagnostics):
        return selected

    return frozenset(code for code in selected if not rules()[code].rule.needs_whole_file)


def checked_files(
    baseline: Baseline, reports: Sequence[FileReport], selections: Sequence[frozenset[str]], scopes: Iterable[str],
    selected: frozenset[str],
) -> list[Checked]:
    """A ``Checked`` per report (in order), then one per vanished file the baseline names."""
    checked = [
        Checked(baseline.file_key(report.file, report.path), report.diagnostics, checked_codes(report, codes))
        for report, codes in zip(reports, selections, strict=False)
    ]
    return checked + vanished(baseline, {file.key for file in checked}, scopes, selected)


def apply(reports: Sequence[FileReport], outcome: Match, show_accepted: bool) -> None:
    """Leave the accepted findings out of the reports (or mark them, ``--show-accepted``)."""
    for report, file in zip(reports, outcome.files, strict=False):
        keep = [i for i in range(len(report.diagnostics)) if show_accepted or i not in file.accepted]
        report.accepted = {n: file.accepted[i].reason for n, i in enumerate(keep) if i in file.accepted}
        report.excerpts = {n: report.excerpts[i] for n, i in enumerate(keep) if i in report.excerpts}
        report.fingerprints = [file.fingerprints[i] for i in keep]
        report.diagnostics = [report.diagnostics[i] for i in keep]

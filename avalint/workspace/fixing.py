"""``avalint fix``'s work on each file (SPEC §4, §7, §9): read it, fix its bytes, then salvage, show or
write what came out, and count it all.

Files are fixed in place, atomically, and only when something changed; a file
fixed in place or to ``-o FILE`` is staged: each round's bytes go to a
temporary file beside the target, are read back from it to be verified, and
that very file replaces the target. Standard input's fixed bytes go to
standard output; ``--diff`` and ``--check`` write nothing.

The command line (``avalint.cli.fix``) reads the options into ``FixFlags``, runs
``fix_all`` and prints: what the work on a file has to say reaches it as
``Said`` events, as they happen, and what was fixed, what remains and the counts
are in the ``FixRun`` returned.
"""

from __future__ import annotations

import contextlib
import copy
import io
import os
import stat
import sys
import traceback
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any

from avalint.core.diagnostics import json_ready
from avalint.core.errors import Error
from avalint.core.wording import plural
from avalint.reporting.reporters import FileReport, printable
from avalint.workspace.pipeline import each_in_workers

if TYPE_CHECKING:
    from avalint.analysis.engine import Contents
    from avalint.core.writing import Staged
    from avalint.repair.fixer import Decoded, FixResult, Stored, Verifier


@dataclass(frozen=True)
class FixFlags:
    """What ``fix`` does with each file beside the shared options (all off: fix in place, as ``check --fix``)."""

    diff: bool = False
    check_only: bool = False
    output: str | None = None
    backup: bool = False
    exit_non_zero_on_fix: bool = False
    salvage: bool = False
    in_place: bool = False
    as_json: bool = False


class FixRefused(Error, ValueError):
    """Inputs ``fix`` cannot do what was asked with (an archive member, several for one ``-o``); the
    message says why (exit status 2)."""


class Kind(Enum):
    """What a ``Said`` is, and so where the command line puts it."""

    NOTE = "note"  # what was done to a file, or would be: standard error, unless -q
    ERROR = "error"  # why a file was not fixed, or not written: standard error
    TRACEBACK = "traceback"  # the traceback of the error that stopped a fix: standard error, with --verbose
    DIFF = "diff"  # what fixing would change, field by field (--diff): standard output
    SALVAGE = "salvage"  # what salvage would keep and drop (--salvage --diff): standard output
    OUT = "out"  # what a worker process printed to standard output while it fixed a file, as printed
    ERR = "err"  # what a worker process printed to standard error while it fixed a file, as printed


@dataclass(frozen=True)
class Said:
    """One thing the work on a file has to say: its ``kind`` and its text (without a final newline, but
    for ``OUT``, ``ERR`` and ``TRACEBACK``, which are printed as they are)."""

    kind: Kind
    text: str


Tell = Callable[[Said], None]


def fix_all(run, paths, flags: FixFlags, tell: Tell, *, jobs: int = 1, verify: Verifier | None = None,
            decoded: Decoded | None = None) -> FixRun:
    """Every file of ``paths`` fixed (``run``: the resolved run, its sources and each one's settings), its
    outcome in the returned ``FixRun``; what each file's work says goes to ``tell`` as it happens.

    With ``jobs`` > 1, that many at a time in worker processes (what each says comes in the files'
    order), unless a file's bytes go to standard output (standard input, ``-o``). ``verify`` judges
    each round of a fix (``avalint.repair.fixer.fix_bytes``; None: SPEC §7's verification), and
    ``decoded`` sees each model a fix decodes (``fix_bytes``'s; with ``jobs`` > 1, in the workers).
    ``FixRefused`` for inputs that cannot be fixed as asked."""
    sources = run.sources(paths)
    _refuse_sources(sources, flags.output, flags.backup)
    fixing = FixRun(run, paths, sources, flags, tell, verify, decoded)
    if jobs > 1 and len(sources) > 1 and flags.output is None and not any(s.is_stdin for s in sources):
        fixing.fix_in_workers(sources, jobs)
    else:
        for source in sources:
            fixing.fix(source)
    return fixing


_running: FixRun | None = None  # the run a forked fix worker inherits (``FixRun.fix_in_workers``)


def _fix_in_worker(source) -> _Fixed:
    """In a worker process: one file fixed as the run would, what it printed captured."""
    assert _running is not None  # set before the workers are forked
    fixing = _running.fresh()
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        fixing.fix(source)
    records = {name: getattr(fixing, name) for name in fixing.RECORDS}
    return _Fixed(fixing.left, records, fixing.counters(), out.getvalue(), err.getvalue())


@dataclass(frozen=True)
class _Fixed:
    """What fixing one file in a worker did: ``FixRun``'s records of it and what it printed."""

    left: list
    records: dict[str, dict]  # attribute name -> what it recorded of the file
    counters: tuple[int, ...]
    out: str
    err: str


def _refuse_sources(sources, output, backup: bool) -> None:
    """``FixRefused`` for inputs ``fix`` cannot write back: archive members and URLs, several for one ``-o``,
    standard input with ``--backup``."""
    archived = next((source for source in sources if source.member is not None), None)
    if archived is not None:
        where = getattr(archived.member, "archive", None) or archived.display
        raise FixRefused(f"fix writes files on disk, never into an archive or a URL ({where}): extract or copy "
                         "the files, fix them, and put them back")
    if output is not None and len(sources) != 1:
        raise FixRefused(f"-o {output} takes exactly one input file, but {len(sources)} were given")
    if backup and any(source.is_stdin for source in sources):
        raise FixRefused("--backup keeps the original of a file fixed in place; standard input has none")


class FixRun:
    """One ``fix`` run over its files: each fixed and written (or shown), and what came of it.

    ``left`` holds ``(source, FileReport of the findings that remain)`` per file; ``applied``,
    ``counted`` and ``salvages`` what was fixed and salvaged, by the file's name as reports show it
    (``document``); the counters add up the files.
    """

    def __init__(self, run, paths, sources, flags: FixFlags, tell: Tell, verify: Verifier | None = None,
                 decoded: Decoded | None = None) -> None:
        self.run, self.paths, self.tell, self.verify, self.decoded = run, paths, tell, verify, decoded
        diff, check_only, output, as_json = flags.diff, flags.check_only, flags.output, flags.as_json
        self.diff, self.check_only, self.output, self.backup = diff, check_only, output, flags.backup
        self.salvage, self.in_place, self.as_json = flags.salvage, flags.in_place, as_json
        excluded_stdin = "-" in paths and not any(source.is_stdin for source in sources)  # --force-exclude
        writes_data = not (diff or check_only) and (
            output == "-" or (output is None and (excluded_stdin or any(source.is_stdin for source in sources)))
        )
        # Standard output carries the fixed bytes or the diff; everything else then goes to stderr.
        self.findings_to_stderr = writes_data or diff
        if as_json and self.findings_to_stderr:
            raise FixRefused("--output-format json writes to standard output, which here carries the "
                             + ("diff" if diff else "fixed bytes"))
        self.applied: dict[str, list] = {}  # display -> the fixes applied (or that would be), for --output-format json
        self.left: list[tuple] = []  # (source, FileReport of the findings that remain)
        self.failed = self.changed_files = self.fixed_total = self.unsafe_total = 0
        self.salvage_status = self.salvaged = 0
        self.salvages: dict[str, tuple] = {}  # display -> (SalvageReport, written), for --output-format json
        self.counted: dict[str, tuple | None] = {}  # display -> FixResult.counts, for --output-format json
        self.stdout = sys.stdout.buffer
        self.tree = os.path.realpath(run.root)
        if writes_data and excluded_stdin:
            _pass_through(sys.stdin.buffer.read(), self.stdout)  # a filter passes on what it was told to leave alone

    COUNTERS = ("failed", "changed_files", "fixed_total", "unsafe_total", "salvaged")
    # What records something per file, by its name as reports show it: a worker's are taken in.
    RECORDS = ("applied", "salvages", "counted")

    def fresh(self) -> FixRun:
        """The same run with nothing done yet (for one file fixed in a worker)."""
        fresh = copy.copy(self)
        fresh.left = []
        for name in self.RECORDS:
            setattr(fresh, name, {})
        for name in (*self.COUNTERS, "salvage_status"):
            setattr(fresh, name, 0)
        return fresh

    def counters(self) -> tuple[int, ...]:
        return (*(getattr(self, name) for name in self.COUNTERS), self.salvage_status)

    def fix_in_workers(self, sources: list, jobs: int) -> None:
        """Fix ``sources`` in ``jobs`` worker processes, taking in each file's outcome in their order."""
        global _running
        _running = self
        try:
            each_in_workers(_fix_in_worker, [(source,) for source in sources], jobs,
                            lambda index, done: self._take(sources[index], done))
        finally:
            _running = None

    def _take(self, source, done) -> None:
        if not isinstance(done, _Fixed):  # the worker died or raised: a report with a status
            self._error(f"avalint: error: {printable(source.display)}: not fixed ({done.status}): "
                        f"{done.status_detail}")
            self.failed += 1
            self.left.append((source, done))
            return
        if done.out:
            self.tell(Said(Kind.OUT, done.out))
        if done.err:
            self.tell(Said(Kind.ERR, done.err))
        self.left.extend(done.left)
        for name, record in done.records.items():
            getattr(self, name).update(record)
        for name, value in zip(self.COUNTERS, done.counters, strict=False):
            setattr(self, name, getattr(self, name) + value)
        self.salvage_status = max(self.salvage_status, done.counters[-1])

    @property
    def dry(self) -> bool:
        """--diff or --check: nothing is written."""
        return self.diff or self.check_only

    def to_stdout(self, source) -> bool:
        return self.output == "-" or (self.output is None and source.is_stdin)

    def note(self, message: str) -> None:
        self.tell(Said(Kind.NOTE, message))

    def _error(self, message: str) -> None:
        self.tell(Said(Kind.ERROR, message))

    def fix(self, source) -> None:
        """Fix one file: read it, fix its bytes, then salvage, show or write what came out."""
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.engine import Contents, unreadable

        settings = self.run.settings_for(source)
        if source.error is not None:
            self.left.append((source, FileReport(source.display, source.path, None,
                                                 unreadable(source.display, source.error, settings))))
            return
        read = self._read(source, settings)
        if read is None:
            return
        data, before = read
        del read
        staging = self._staging(source)
        if staging is None:
            self._fix_read(source, data, data, before, settings, None)
            return
        kept = data if source.is_stdin else None  # standard input cannot be read again
        contents = Contents(data)
        del data  # the fixer takes the bytes: they go once decoded
        try:
            self._fix_read(source, contents, kept, before, settings, staging)
        finally:
            staging.discard()

    def _staging(self, source) -> _Staging | None:
        """The store of the fixed bytes of a file that is to replace one (in place or -o FILE), or None when
        they are held in memory (--diff, --check, --salvage, standard output)."""
        if self.dry or self.salvage or self.to_stdout(source):
            return None
        if self.output is not None:
            return _Staging(self.output, None, replacing=False)
        return _Staging(source.path, source.tree or self.tree, replacing=True)

    def _fix_read(self, source, given: bytes | Contents, kept: bytes | None, before, settings,
                  staging: _Staging | None) -> None:
        """Fix the bytes read (``given``; ``kept`` the original bytes while they are still held), then salvage,
        show or write what came out."""
        result = self._fixed(source, given, kept, before, settings, staging)
        if result is None:
            return
        self.left.append((source, FileReport(source.display, source.path, result.size_after, list(result.remaining))))
        self.unsafe_total += result.unsafe_available
        if result.salvage is not None:
            self._salvaged(source, result, kept, before, settings)
            return
        if result.refused:
            self._error(f"{printable(source.display)}: {result.refused}")
        if result.changed:
            self.applied[source.display] = list(result.applied)
            self.counted[source.display] = result.counts
        if self.dry:
            self._dry(result)
        elif result.refused:
            # Nothing is written to a file avalint cannot read to the end, not even a copy;
            # a filter (to standard output) passes it through unchanged.
            if self.to_stdout(source):
                _pass_through(kept, self.stdout)
        else:
            self._written(source, result, kept, before, settings, staging)

    def _read(self, source, settings):
        """(bytes, snapshot of the file or None for standard input), or None when it cannot be read."""
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.engine import unreadable
        from avalint.core.reading import read_regular
        from avalint.core.writing import snapshot

        try:
            if source.is_stdin:
                return sys.stdin.buffer.read(), None
            data, info = read_regular(source.path, tree=source.tree)
            return data, snapshot(source.path, data, info)
        except OSError as error:
            self.left.append((source, FileReport(source.display, source.path, None,
                                                 unreadable(source.display, error, settings))))
            return None

    def _fixed(self, source, given: bytes | Contents, kept: bytes | None, before, settings,
               staging: _Staging | None):
        """The ``FixResult`` of the file's bytes, or None after a fix failed (reported, nothing written)."""
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.engine import InternalError
        from avalint.core.writing import WriteError
        from avalint.repair.fixer import fix_bytes
        from avalint.repair.salvage import salvage_fix

        try:
            fixer: Callable[..., FixResult] = salvage_fix if self.salvage else fix_bytes
            # A store holds the fixed bytes; the snapshot's SHA-256 is that of the bytes handed over.
            extra: dict[str, Any] = (
                {} if staging is None else {"store": staging, "digest": None if before is None else before.digest}
            )
            if self.verify is not None:
                extra["verify"] = self.verify
            if self.decoded is not None:
                extra["decoded"] = self.decoded
            return fixer(given, settings, unsafe=self.run.unsafe_fixes_for(source), file=source.display,
                         explain=self.diff, **extra)
        except (InternalError, WriteError) as error:  # WriteError: the store's temporary file could not be read
            self.tell(Said(Kind.TRACEBACK, "".join(traceback.format_exception(error))))
            self._error(f"avalint: error: {printable(str(error))}; {printable(source.display)} was not written")
            self.failed += 1
            if self.to_stdout(source):
                _pass_through(kept, self.stdout)
            return None

    def _salvaged(self, source, result, data: bytes | None, before, settings) -> None:
        # Imported here for start-up time: only this path needs it.
        from avalint.core.writing import WriteError

        self.salvage_status = max(self.salvage_status, result.salvage.exit_status)
        self.salvages[source.display] = (result.salvage, False)
        if result.applied:
            self.applied[source.display] = list(result.applied)
        try:
            written = _salvaged(
                source, result, before, self.output, (self.diff, self.check_only), self.in_place, self.backup,
                self.tell, source.tree or self.tree,
            )
        except WriteError as error:
            self._unwritten(source, data, settings, error)
            return
        self.salvaged += written
        self.salvages[source.display] = (result.salvage, bool(written) and not self.dry)

    def _dry(self, result) -> None:
        """--diff shows what would change, --check says which file would."""
        if not result.changed:
            return
        self.changed_files += 1
        self.fixed_total += result.fixed
        if self.diff:
            self.tell(Said(Kind.DIFF, render_diff(result)))
        else:
            self.note(f"Would fix {printable(result.file)}: {_summary(result)}")

    def _written(self, source, result, kept: bytes | None, before, settings, staging: _Staging | None) -> None:
        """The fixed bytes to standard output, -o or the file itself (only when they changed)."""
        # Imported here for start-up time: only this path needs it.
        from avalint.core.writing import WriteError, read_unchanged

        try:
            if self.to_stdout(source):
                _pass_through(result.data, self.stdout)
            elif self.output is not None or result.changed:
                if staging is None:
                    fixed: bytes | _Staging = result.data
                elif result.changed:
                    fixed = staging
                else:  # -o of a file left as it was: its bytes, read again
                    fixed = read_unchanged(source.path, before) if kept is None else kept
                _write(source, fixed, kept, before, self.output, self.backup, source.tree or self.tree)
        except WriteError as error:
            self._unwritten(source, kept, settings, error, result.stored)
            return
        if result.changed:
            self.changed_files += 1
            self.fixed_total += result.fixed
            self.note(f"Fixed {printable(source.display)}: {_summary(result)}")

    def _unwritten(self, source, data: bytes | None, settings, error: Exception, stored=None) -> None:
        self._error(f"avalint: error: {printable(str(error))}")
        self.failed += 1
        self.left[-1] = _unwritten(source, data, settings, stored)

    def document(self) -> dict:
        """``fix --output-format json``: per file the fixes that ran (or would, with --check), each with the
        findings it repaired as it ran; the findings fixed, by code, counted as ``check`` counts them (the
        totals count those); what remains; with --salvage, the salvage report of each damaged file (SPEC §9)."""
        files = []
        for _, report in self.left:
            fixes = self.applied.get(report.file, [])
            salvaged, salvage_written = self.salvages.get(report.file, (None, False))
            counts = self.counted.get(report.file)
            if counts is None:  # counted by the fixes applied
                counts = tuple((f.code, f.rule, f.count) for f in fixes)
            files.append({
                "file": report.file,
                "written": salvage_written if salvaged is not None else bool(fixes) and not self.check_only,
                "fixed": [{"code": f.code, "rule": f.rule, "applicability": f.applicability.value, "count": f.count,
                           "description": f.description} for f in fixes],
                "findings_fixed": [{"code": code, "rule": rule, "count": count} for code, rule, count in counts],
                "remaining": [d.to_dict() for d in report.new],
                **({} if salvaged is None else {"salvage": json_ready(salvaged.to_dict())}),
            })
        return {
            "files": files,
            "fixed": sum(entry["count"] for file in files for entry in file["findings_fixed"]),
            "remaining": sum(len(file["remaining"]) for file in files),
        }


def salvaged_name(path: str) -> str:
    """robot.ava -> robot.salvaged.ava, beside it (§9)."""
    stem = path[:-4] if path.lower().endswith(".ava") else path
    return f"{stem}.salvaged.ava"


def _salvaged(
    source, result, before, output, dry: tuple[bool, bool], in_place: bool, backup: bool, tell: Tell, tree: str
) -> int:
    """Report one salvaged file and write it where asked (§9); the number of files written, or that
    would be with ``dry`` (--diff, --check): 0 or 1."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import write_new

    def note(message: str) -> None:
        tell(Said(Kind.NOTE, message))

    name = printable(source.display)
    report = result.salvage
    diff, check_only = dry
    if diff:
        tell(Said(Kind.SALVAGE, render_salvage(result)))
    elif check_only:
        note(f"Would salvage {name}: {report.outcome}, keeping {report.kept.text()}")
    if diff or check_only:
        return int(result.refused is None)
    for line in report.lines():
        note(f"{name}: {printable(line)}")
    if result.refused:
        tell(Said(Kind.ERROR, f"{name}: {result.refused}; nothing was written"))
        return 0
    if output == "-" or (output is None and source.is_stdin):
        sys.stdout.buffer.write(result.data)
        sys.stdout.buffer.flush()
        target = "standard output"
    elif output is not None or in_place:
        _write(source, result.data, result.original, before, output, backup, tree)
        target = output or source.path
    else:
        target = salvaged_name(source.path)
        write_new(target, result.data, mode=_mode(before))
    # Said once the bytes are where they were to go (a refused write raises before this).
    fixed = f"; then fixed {_summary(result)}" if result.applied else ""
    note(f"Salvaged {name} -> {printable(target)} ({plural(len(result.data), 'byte')} written): {report.outcome}, "
         f"kept {report.kept.text()}{fixed}")
    return 1


def render_salvage(result) -> str:
    """What salvage would keep and drop, written nowhere (--salvage --diff)."""

    name = printable(result.file)
    report = result.salvage
    lines = [f"--- {name} ({len(result.original)} bytes, damaged)"]
    lines.append(
        f"+++ {name} (salvaged, {plural(result.size_after, 'byte')})" if result.refused is None
        else f"+++ nothing: {result.refused}"
    )
    lines.extend(printable(line) for line in report.lines())
    if result.applied:
        lines.append(f"then fixed: {_summary(result)}")
    return "\n".join(lines)


def _mode(before) -> int | None:
    """The permission bits of the file read (a ``writing.Snapshot``), or None."""
    return None if before is None else stat.S_IMODE(before.info.st_mode)


def _write(
    source, fixed: bytes | _Staging, original: bytes | None, before, output: str | None, backup: bool, tree: str
) -> None:
    """Write the fixed bytes to ``-o`` or in place (with the backup first: of ``original``, or of the file
    read again when its bytes are no longer held); ``WriteError`` if not."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import (
        WriteError,
        check_link,
        check_writable,
        read_unchanged,
        write_atomic,
        write_backup,
        write_output,
    )

    if output is not None:
        if isinstance(fixed, _Staging):
            fixed.commit(None)
        else:
            write_output(output, fixed)
        return
    check_writable(source.path)  # no backup of a file that cannot be replaced
    check_link(source.path, tree)
    if backup:
        kept: str | None = write_backup(
            source.path, read_unchanged(source.path, before) if original is None else original, before.info
        )
    else:
        kept = None
    try:
        if isinstance(fixed, _Staging):
            fixed.commit(before)
        else:
            write_atomic(source.path, fixed, expect=before)
    except WriteError:
        if kept is not None:
            with contextlib.suppress(OSError):
                os.unlink(kept)  # the file was not replaced: its backup would only be a stray copy
        raise


class _Staging:
    """The fixer's store (``fixer.Store``) for the file that replaces ``target`` (in place, or -o FILE).

    Each round's bytes go to a temporary file beside the target (``writing.Staged``) and are read
    back from it to be verified; that very file then replaces the target (``commit``), so the bytes
    written are those verified and a large file is never held whole beside its model. Where no
    temporary file can be made or written there (a read-only file, a link out of the ``tree``, a
    FIFO named by -o, a full disk), the bytes are held in memory, and the write that follows says
    why it cannot be done.
    """

    def __init__(self, target: str, tree: str | None, *, replacing: bool) -> None:
        self.target, self.tree, self.replacing = target, tree, replacing
        self.staged: Staged | None = None
        self.held: bytes | None = None
        self.tried = False

    def write(self, pieces: Iterable[bytes | memoryview]) -> None:
        # Imported here for start-up time: only this path needs it.
        from avalint.core.writing import WriteError

        if not self.tried:
            self.tried = True
            self.staged = self._open()
        if self.staged is not None:
            try:
                self.staged.write(pieces)
                return
            except WriteError:
                self.staged = None  # removed: the bytes are held from here on
        self.held = b"".join(pieces)

    def read(self) -> bytes:
        """The bytes written, read back (``WriteError`` when the temporary file cannot be read)."""
        if self.staged is not None:
            return self.staged.read()
        assert self.held is not None  # read follows write
        return self.held

    def commit(self, expect) -> None:
        """The target replaced by the last bytes written (``expect``: the snapshot of the file fixed in place)."""
        # Imported here for start-up time: only this path needs it.
        from avalint.core.writing import write_atomic, write_output

        if self.staged is not None:
            staged, self.staged = self.staged, None
            staged.commit(expect)
            return
        assert self.held is not None  # commit follows write
        if self.replacing:
            write_atomic(self.target, self.held, expect=expect)
        else:
            write_output(self.target, self.held)

    def discard(self) -> None:
        """The temporary file removed, unless committed."""
        if self.staged is not None:
            self.staged.discard()
            self.staged = None
        self.held = None

    def _open(self) -> Staged | None:
        # Imported here for start-up time: only this path needs it.
        from avalint.core.writing import Staged, WriteError, check_link

        try:
            if self.tree is not None:
                check_link(self.target, self.tree)
            return Staged(self.target)
        except WriteError:
            return None


def _unwritten(source, data: bytes | None, settings, stored: Stored | None = None) -> tuple:
    """A file whose fix could not be written keeps every finding, the fixable ones too: ``left``'s entry
    (``stored``: what the fixer says of the original, when it holds its bytes no longer)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.engine import check_bytes

    if stored is not None:
        return source, FileReport(source.display, source.path, stored.size_before, list(stored.diagnostics_before))
    assert data is not None  # the bytes are held unless the fixer has a store
    return source, FileReport(source.display, source.path, len(data), check_bytes(data, settings, source.display))


def _pass_through(data: bytes | None, stream) -> None:
    assert data is not None  # what goes to standard output is held in memory (no store)
    stream.write(data)
    stream.flush()


def _summary(result) -> str:
    """``N findings (CODE rule xK, ...); A -> B bytes``: the findings fixed, counted as ``check`` counts them."""
    counts: Counter[tuple[str, str]] = Counter()
    if result.counts is None:
        for applied in result.applied:
            counts[(applied.code, applied.rule)] += applied.count
    else:
        counts.update({(code, rule): count for code, rule, count in result.counts})
    parts = [f"{code} {rule}" + (f" x{count}" if count > 1 else "") for (code, rule), count in sorted(counts.items())]
    return f"{plural(result.fixed, 'finding')} ({', '.join(parts)}); {result.size_before} -> {result.size_after} bytes"


def render_diff(result) -> str:
    """A readable account of what fixing would change: per fix, the findings, the fields, the sizes."""

    name = printable(result.file)
    lines = [
        f"--- {name} ({plural(len(result.original), 'byte')})",
        f"+++ {name} (fixed, {plural(len(result.data), 'byte')})",
    ]
    for applied in result.applied:
        lines.append(f"{applied.code} {applied.rule} [{applied.applicability.value}]: {applied.description}")
        for pointer, message in applied.findings:
            lines.append(f"  finding {pointer or '/'}: {printable(message)}")
        for change in applied.changes:
            lines.append(f"  {change.pointer}: {change.old} -> {change.new}")
        if applied.changes_omitted:
            lines.append(f"  ... and {plural(applied.changes_omitted, 'more changed field')}")
        if applied.size_before != applied.size_after:
            lines.append(f"  bytes: {applied.size_before} -> {applied.size_after}")
    return "\n".join(lines)  # the totals are in the two header lines

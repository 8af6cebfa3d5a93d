"""``avalint check``: check files and report the findings (SPEC §4).

Paths -> sources (discovery) -> one ``FileReport`` each (read, decode, run the
selected rules; in a process pool with ``-j``) -> one reporter -> the output.
Exit status: 0 when nothing at or above ``--fail-on`` remains, 1 when something
does, 2 when avalint could not do its job.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Iterable, Iterator
from dataclasses import replace
from itertools import islice
from time import perf_counter
from typing import Any

import click

from avalint.cli.baseline_options import baseline_options, open_baseline, settle
from avalint.cli.common import (
    EXIT_FAILURE,
    Failure,
    baseline_scopes,
    default_paths,
    echo,
    jobs_option,
    limit_options,
    max_findings_option,
    open_output,
    reporting_errors,
    resolve,
    shared_options,
    worker_count,
)
from avalint.cli.describe import PROVENANCE_FORMATS, describe, now
from avalint.reporting.reporters import FORMATS, MACHINE_FORMATS, STATISTICS_FORMATS, cap_files, keep_for
from avalint.workspace.discovery import is_archive

# A run is long enough for a progress bar (on a terminal's stderr) from this many
# files or bytes on.
PROGRESS_FILES = 50
PROGRESS_BYTES = 64 * 1024 * 1024
# Formats with no room for a summary: what the baseline accepted goes to standard error.
SUMMARY_ON_STDERR = frozenset({"json", "json-lines", "gitlab"})
MAX_BATCH = 256  # files per batch at most: a batch is one message each way, its reports come back together
STREAM_BATCH = 8  # files per batch when how many there are is not known yet (a URL being listed)
HTML_THUMBNAILS = 200  # files with findings drawn in the html format, unless configured


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("paths", nargs=-1)  # avalint judges the paths (AVA100), not click
@click.option(
    "--output-format", "output_format", type=click.Choice(list(FORMATS)), default=None,
    envvar="AVALINT_OUTPUT_FORMAT", help="How to write the findings [default: output-format, else text].",
)
@click.option("-o", "--output", "output", metavar="FILE", help="Write the report to FILE instead of standard output.")
@click.option("--exit-zero", is_flag=True, help="Exit 0 even when findings remain (2 still means avalint failed).")
@click.option("--statistics", is_flag=True, help="Show the number of findings per code instead of the findings.")
@click.option("--no-cache", "no_cache", is_flag=True, envvar="AVALINT_NO_CACHE",
              help="Check every file again instead of reusing the results in .avalint_cache/.")
@click.option("--cache-dir", "cache_dir", metavar="DIR", envvar="AVALINT_CACHE_DIR",
              help="Keep the cache in DIR [default: .avalint_cache in the project root].")
@click.option("--html-thumbnails", "html_thumbnails", type=click.IntRange(min=0), default=None, metavar="N",
              help="The html format draws the first N files with findings [default: html-thumbnails, else 200].")
@click.option("--fix", "fix", is_flag=True, help="Apply the fixes (as `avalint fix`), then report what remains.")
@click.option("--fix-only", "fix_only", is_flag=True, help="Apply the fixes and report nothing of what remains.")
@click.option("--show-fixes", "show_fixes", is_flag=True, help="List, per file, what `avalint fix` repairs.")
@click.option("--show-files", "show_files", is_flag=True, help="List the files the run would check, and stop.")
@click.option("--show-settings", "show_settings", is_flag=True,
              help="Show the settings in force for the first file, and where each came from, and stop.")
@click.option("--watch", "watch", is_flag=True,
              help="Check again whenever a named file or directory, or the configuration, changes (Ctrl-C stops).")
@click.option("--scheduler", "scheduler", metavar="ADDRESS",
              help="Check on the Dask cluster at ADDRESS (local: a LocalCluster of -j workers); needs avalint[dask].")
@baseline_options(writing=True)
@limit_options
@max_findings_option
@shared_options
@jobs_option
def check(paths, output_format, output, exit_zero, statistics, no_cache, cache_dir, html_thumbnails,
          fix, fix_only, show_fixes, show_files, show_settings, watch, scheduler, timeout, max_memory, max_findings,
          baseline, common):
    """Check AVA files (and *.ava files under directories; - reads standard input)."""
    given_format = output_format

    def once() -> int:
        started = now()
        run = resolve(common)
        output_format = given_format or run.config.output_format or "text"
        if show_files or show_settings:
            from avalint.cli.settings import show

            return show(run, default_paths(paths, common), cache_dir, show_settings, given_format)
        if fix or fix_only:
            from avalint.cli.fix import _fix

            if baseline.write or baseline.prune:
                raise Failure("--fix changes the files; write or prune the baseline in a run of its own")
            return _fix(default_paths(paths, common), False, False, None, False, False, common,
                        baseline=baseline, fix_only=fix_only, as_json=output_format == "json")
        if statistics and output_format not in STATISTICS_FORMATS:
            raise Failure(
                f"--statistics shows counts instead of findings, in {', '.join(STATISTICS_FORMATS)} output; "
                f"--output-format {output_format} carries the findings themselves: use one or the other"
            )
        accepted = open_baseline(run, baseline)
        chosen = default_paths(paths, common)
        found = run.iter_sources(chosen, cache_dir)
        # A URL's files and an archive's members are checked as their listing finds them, and the files
        # of a run on a cluster found while it starts; the others are all known first.
        streamed = scheduler is not None or any("://" in path or is_archive(path) for path in chosen)
        sources = [] if streamed else list(found)
        stdout = sys.stdout
        to_terminal = output in (None, "-") and _isatty(stdout)
        # What the output shows of each file's findings is held; the rest only counted.
        keep = keep_for(output_format, statistics=statistics, max_findings=max_findings,
                        silent=common.quiet >= 2 and output in (None, "-"),
                        every=bool(accepted is not None and accepted.entries) or baseline.write or baseline.prune
                        or show_fixes)
        show_progress = (
            common.quiet == 0
            and _isatty(sys.stderr)
            and (output_format not in MACHINE_FORMATS or not to_terminal)
        )
        reports = check_sources(
            run,
            _kept(found, sources) if streamed else sources,
            jobs=worker_count(common.jobs),
            excerpts=output_format in ("text", "html") and not statistics,
            hashed=output_format in (*PROVENANCE_FORMATS, "html"),
            progress=show_progress,
            cache=None if no_cache else _cache(run, cache_dir),
            limits=_limits(run, timeout, max_memory),
            scheduler=scheduler,
            keep=keep,
        )
        if not sources and common.quiet == 0:
            click.echo("avalint: warning: no .ava files found under the given paths", err=True)
        not_checked = _report_statuses(reports, common.verbose)
        outcome = settle(run, baseline, accepted, sources, reports, baseline_scopes(chosen, common))
        if outcome.written:
            return 0
        if output_format == "html":
            limit = html_thumbnails if html_thumbnails is not None else run.config.html_thumbnails
            _attach_thumbnails(run, sources, reports, HTML_THUMBNAILS if limit is None else limit)
        report = build_report(run, reports, output_format, output, statistics, to_terminal)
        report.baseline, report.accepted, report.stale = outcome.shown_as, outcome.accepted, outcome.stale
        report.show_accepted = baseline.show_accepted
        report.max_findings = max_findings
        if max_findings is not None and keep is None:  # every finding was held, to match the baseline
            cap_files(report.files, max_findings)
        if output_format in PROVENANCE_FORMATS:
            describe(run, sources, reports, report, started, None if accepted is None else accepted.path,
                     summaries=output_format == "report")
        from avalint.reporting.reporters import baseline_note, omitted_note, pieces

        if output in (None, "-"):
            if common.quiet < 2:
                for piece in pieces(output_format, report):  # a large report is never whole in memory
                    echo(piece, nl=False)
        else:
            with open_output(output) as stream:
                for piece in pieces(output_format, report):
                    stream.write(piece)
        if show_fixes:
            _show_fixes(report)
        if output_format in SUMMARY_ON_STDERR and common.quiet == 0 and baseline_note(report):
            click.echo(f"avalint: {baseline_note(report)}", err=True)
        if output_format in SUMMARY_ON_STDERR and common.quiet == 0 and omitted_note(report):
            click.echo(f"avalint: {omitted_note(report)}", err=True)
        return EXIT_FAILURE if not_checked else run.exit_status(report.judged(), exit_zero)

    with reporting_errors(common.verbose):
        if watch:
            from avalint.cli.watching import watch_and_check

            status = watch_and_check(once, paths or (".",), common)
        else:
            status = once()
    raise click.exceptions.Exit(status)


def _show_fixes(report) -> None:
    """``--show-fixes``: per file, the findings ``avalint fix`` would repair, by code (on standard error)."""
    from collections import Counter

    from avalint.core.diagnostics import Applicability
    from avalint.reporting.reporters import printable

    for file in report.files:
        counts = Counter(
            f"{d.code} {d.rule}" for d in file.diagnostics
            if d.fix is not None and (d.fix.applicability is Applicability.SAFE or report.unsafe_fixes)
        )
        if counts:
            listed = ", ".join(f"{name} x{count}" if count > 1 else name for name, count in sorted(counts.items()))
            click.echo(f"Would fix {printable(file.file)}: {listed}", err=True)


def _limits(run, timeout: float | None, max_memory: int | None):
    from avalint.workspace.isolation import Limits

    return Limits(timeout if timeout is not None else run.config.timeout, max_memory)


def _report_statuses(reports, verbose: bool) -> int:
    """One line on standard error per file that could not be checked (after its traceback with
    ``--verbose``); how many there were."""
    from avalint.reporting.reporters import printable

    lost = [report for report in reports if report.status is not None]
    for report in lost:
        if verbose and report.status_traceback:
            click.echo(report.status_traceback, err=True, nl=False)
        click.echo(f"avalint: error: {printable(report.file)}: not checked ({report.status}): {report.status_detail}",
                   err=True)
    return len(lost)


def _attach_thumbnails(run, sources, reports, limit: int) -> None:
    """Pictures of the first ``limit`` files with findings, for the html format; a file is read again
    (its bytes were let go once decoded), and one whose bytes are no longer those checked (by SHA-256),
    or standard input, gets none."""
    from avalint.core.reading import read_again
    from avalint.reporting.picture.thumbnails import thumbnails_of

    wanted = [(s, r) for s, r in zip(sources, reports, strict=True) if r.new and r.size is not None][:limit]
    for source, report in wanted:
        if report.path is None or report.sha256 is None or report.changed:
            continue
        data = read_again(report.path, report.size, report.sha256)
        if data is None:
            report.changed = True
        else:
            limit_pixels = run.settings_for(source).options.max_texture_pixels
            report.thumbnails = thumbnails_of(data, report.new, limit_pixels)


def _cache(run, cache_dir: str | None):
    from avalint.workspace.cache import Cache

    return Cache(run.project_root, directory=run.cache_directory(cache_dir))


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, OSError, ValueError):
        return False


def rule_infos() -> dict:
    """Every rule's metadata for the reporters, by code."""
    from avalint.analysis.registry import rules
    from avalint.reporting.reporters import RuleInfo

    return {code: RuleInfo.of(entry) for code, entry in rules().items()}


def build_report(run, reports, output_format, output, statistics, to_terminal):
    from avalint._version import __version__
    from avalint.reporting.reporters import Report

    stream = sys.stdout if output in (None, "-") else None
    width = shutil.get_terminal_size((100, 24)).columns if to_terminal else 100
    return Report(
        files=reports,
        rules=rule_infos(),
        color=output_format in ("text", "concise") and run.use_color(stream),
        quiet=run.common.quiet,
        statistics=statistics,
        unsafe_fixes=run.unsafe_fixes,
        fail_on=run.fail_on,
        cwd=os.getcwd(),
        version=__version__,
        width=width,
        selected=tuple(sorted(run.selected)),
    )


def check_data(data, display: str, path: str | None, settings, excerpts: bool, cache=None, hashed: bool = False):
    """The ``FileReport`` of bytes already read (through ``cache``, an ``avalint.workspace.cache.Cache``, if given).

    ``data`` is ``bytes`` (standard input, kept for the excerpts) or an
    ``engine.Contents`` of the file at ``path``, let go once decoded so a large
    file is not held twice while the rules run. Its excerpts are then read
    again, and dumped only when those bytes hash as the checked ones did: a
    dump never shows bytes other than those its findings are about. The
    SHA-256 of the bytes checked (with ``excerpts`` or ``hashed``: the formats
    that read the file again or give its hash) is the report's ``sha256``;
    whatever reads the file again later compares with it.
    """
    from avalint.analysis.engine import Contents, check_bytes
    from avalint.core.reading import read_again, sha256_of
    from avalint.reporting.reporters import FileReport, excerpts_for

    started = perf_counter()
    size = data.size if isinstance(data, Contents) else len(data)
    # Before the check, which takes the bytes; a cache hit's bytes are those its key was made of.
    sha256 = sha256_of(data.peek() if isinstance(data, Contents) else data) if excerpts or hashed else None
    diagnostics = cache.check(data, settings, display) if cache is not None else check_bytes(data, settings, display)
    report = FileReport(display, path, size, diagnostics, sha256=sha256,
                        omitted=getattr(diagnostics, "omitted", ()), seconds=perf_counter() - started)
    if excerpts and diagnostics and sha256 is not None:
        if isinstance(data, Contents):
            # A cache hit leaves the bytes in place; a check took them.
            data = data.peek() if data.held else read_again(path, size, sha256) if path is not None else None
        if data is None:
            report.changed = True
        else:
            report.excerpts = excerpts_for(diagnostics, data)
    return report


def check_source(source, settings, excerpts: bool = False, cache=None, hashed: bool = False):
    """Read and check one file on disk; an unreadable one is AVA100 (when selected), not an exception."""
    from avalint.analysis.engine import Contents, unreadable
    from avalint.reporting.reporters import FileReport

    if source.error is not None:
        return FileReport(source.display, source.path, None, unreadable(source.display, source.error, settings))
    if source.member is not None:
        return _check_member(source, settings, excerpts, cache, hashed)
    from avalint.core.reading import read_regular

    try:
        contents = Contents(read_regular(source.path, tree=source.tree)[0])
    except OSError as error:
        return FileReport(source.display, source.path, None, unreadable(source.display, error, settings))
    return check_data(contents, source.display, source.path, settings, excerpts, cache, hashed)


def _check_member(source, settings, excerpts: bool, cache, hashed: bool):
    """An archive member, read into memory (never extracted), its size counted as read."""
    from avalint.analysis.engine import unreadable
    from avalint.reporting.reporters import FileReport
    from avalint.workspace.sources import read_member

    try:
        data = read_member(source.member, settings.options.max_archive_member)
    except OSError as error:
        return FileReport(source.display, None, None, unreadable(source.display, error, settings))
    return check_data(data, source.display, None, settings, excerpts, cache, hashed)


def _batch_size(files: int, jobs: int) -> int:
    """Files sent to a worker at a time: one round trip per small file costs more than checking it,
    while a few batches per worker keep the workers evenly loaded."""
    return max(1, min(MAX_BATCH, files // (4 * jobs)))


def check_sources(run, sources: Iterable, *, jobs: int = 1, excerpts: bool = False, progress: bool = False,
                  cache=None, limits=None, scheduler: str | None = None, hashed: bool = False,
                  keep=None) -> list:
    """One ``FileReport`` per source, in the sources' order whatever ``jobs`` is.

    With ``jobs`` > 1, or ``limits`` (an ``avalint.workspace.isolation.Limits`` with a
    timeout or a memory cap), the files are checked in watched worker processes:
    a file that kills its worker is reported ``crashed`` and the rest of its
    batch checked by a fresh one. With ``scheduler``, on that Dask cluster
    (``avalint.workspace.distributed``). Otherwise in this process, one after another.
    ``sources`` that is not a list is checked as it comes (a URL's listing).
    """
    from avalint.workspace.isolation import Limits, guarded

    limits = limits or Limits()
    listed = sources if isinstance(sources, list) else None
    results: dict[int, Any] = {}
    tasks = _tasks(run, sources, results, (excerpts, cache, hashed), keep)
    total = None if listed is None else sum(not source.is_stdin for source in listed)
    if scheduler is not None:
        _on_cluster(tasks, results, scheduler, jobs, limits, progress)
        return [results[index] for index in range(len(results))]
    # A stream (a URL's listing, an archive's members) shows its bar once it has been long enough.
    progress = progress and (listed is None or _long(listed))
    if limits.supervised or (jobs > 1 and (total is None or total > 1)):
        _supervised(tasks, total, results, jobs, limits, progress)
    else:
        with _Progress(progress, total) as bar:
            for index, task in tasks:
                results[index] = guarded(check_source, *task)
                bar.advance()
    return [results[index] for index in range(len(results))]


def _tasks(run, sources: Iterable, results: dict, wanted: tuple, keep=None) -> Iterator[tuple[int, tuple]]:
    """``(index, (source, settings, excerpts, cache, hashed))`` per file to read, as ``sources`` come
    (``wanted`` is ``(excerpts, cache, hashed)``); standard input is read and checked here, its report
    put in ``results``."""
    for index, source in enumerate(sources):
        settings = run.settings_for(source)
        if keep is not None:
            settings = replace(settings, keep=keep)  # the findings to hold in full (engine.Keep)
        if source.is_stdin:
            results[index] = check_data(sys.stdin.buffer.read(), source.display, None, settings, *wanted)
        else:
            yield index, (source, settings, *wanted)


def _kept(sources: Iterable, into: list) -> Iterator:
    """``sources`` as they come, each also appended to ``into``."""
    for source in sources:
        into.append(source)
        yield source


def _batched(tasks: Iterable, size: int, grow: bool = False) -> Iterator[list]:
    """``tasks`` in lists of ``size``; with ``grow`` (a stream of unknown length) the first are small,
    so checking starts at once, and each is twice the one before, up to ``MAX_BATCH``."""
    iterator = iter(tasks)
    while batch := list(islice(iterator, size)):
        yield batch
        if grow:
            size = min(2 * size, MAX_BATCH)


def _on_cluster(tasks: Iterator, results: dict, scheduler: str, jobs: int, limits, progress: bool) -> None:
    """Check on a Dask cluster: the workers read the files (the cache stays on this machine, unused).
    A local cluster starts (seconds) while the files are found, in a thread of their own; no file
    needs no cluster, and a cluster that cannot start is then no error (as when none was started)."""
    from avalint.workspace import distributed

    if scheduler != distributed.LOCAL:
        on_disk = list(tasks)
        if on_disk:
            try:
                with distributed.connect(scheduler, worker_count(jobs)) as client:
                    _check_on(client, on_disk, results, limits, progress)
            except distributed.SchedulerError as error:
                raise Failure(str(error)) from None
        return
    # Named as the workers read them in that thread too (``batches_of`` then finds them so).
    found = _Ahead((index, task, (distributed.absolute(task[0]), *task[1:])) for index, task in tasks)
    try:
        with distributed.connect(scheduler, worker_count(jobs)) as client:
            on_disk = found.all()
            if on_disk:
                _check_on(client, on_disk, results, limits, progress)
    except distributed.SchedulerError as error:
        if found.all():
            raise Failure(str(error)) from None
    finally:
        found.stop()


def _check_on(client, on_disk: list, results: dict, limits, progress: bool) -> None:
    """``on_disk``: ``(index, task[, the task sent])`` of every file to read."""
    from avalint.workspace import distributed

    # Every file is known by now: those read here (standard input) are in ``results``.
    progress = progress and _long([source for _, (source, *_), *_ in on_disk], len(on_disk) + len(results))
    with _Progress(progress, len(on_disk)) as bar:
        def report(number: int, file_report) -> None:
            index, (source, *_), *_ = on_disk[number]
            if file_report.path is not None:  # the worker read it by its absolute path
                file_report.path = source.path
            results[index] = file_report
            bar.advance()

        sent = [entry[-1] for entry in on_disk]
        distributed.check_batches(client, distributed.batches_of(sent, client), limits, report)


class _Ahead:
    """The items of an iterator taken in a thread of their own (a daemon: it never holds the run up at
    its end), while this thread does something else; ``all`` waits for them, and raises what taking
    them raised. Ctrl-C interrupts the wait."""

    def __init__(self, items: Iterable) -> None:
        import threading

        self._items = iter(items)
        self._taken: list = []
        self._error: BaseException | None = None
        self._stopped = False
        self._thread = threading.Thread(target=self._take, name="avalint-find", daemon=True)
        self._thread.start()

    def _take(self) -> None:
        try:
            for item in self._items:
                if self._stopped:
                    return
                self._taken.append(item)
        except BaseException as error:  # noqa: BLE001 - raised again in the thread that waits for them
            self._error = error

    def all(self) -> list:
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._taken

    def stop(self) -> None:
        """Take no more (the run ends early: Ctrl-C, an error)."""
        self._stopped = True


def _supervised(tasks: Iterable, total: int | None, results: dict, jobs: int, limits, progress: bool) -> None:
    """Check in watched workers (even with ``-j 1``): a file past the timeout or the memory cap, or one
    that kills its worker, is abandoned with a status, its worker replaced, and the rest of its batch
    checked by another. Batches are made as workers take them, so a stream of tasks is checked as it
    comes."""
    from avalint.analysis.registry import rules
    from avalint.workspace.isolation import Supervisor

    rules()  # loaded here once: every worker forked (a fresh one each RECYCLE_FILES files) starts with them
    size = STREAM_BATCH if total is None else _batch_size(total, jobs)
    with _Progress(progress, total) as bar:
        def report(index: int, file_report) -> None:
            results[index] = file_report
            bar.advance()

        Supervisor(check_source, jobs, limits).run(_batched(tasks, size, grow=total is None), report)


def _long(sources, count: int | None = None) -> bool:
    """Whether a run of ``sources`` (``count`` of them, if some are not in the list) is long enough."""
    if (len(sources) if count is None else count) >= PROGRESS_FILES:
        return True
    total = 0
    for source in sources:
        if source.path is not None and source.error is None:
            try:
                total += os.path.getsize(source.path)
            except OSError:
                continue
    return total >= PROGRESS_BYTES


class _Progress:
    """A transient rich progress bar on standard error, or nothing. ``total`` None: a stream of files of
    unknown length, counted, its bar shown once ``PROGRESS_FILES`` of them have been checked."""

    def __init__(self, enabled: bool, total: int | None) -> None:
        self.enabled = enabled and (total is None or total > 0)
        self.total = total
        self._progress: Any = None
        self._task: Any = None
        self._done = 0

    def __enter__(self) -> _Progress:
        if self.enabled and self.total is not None:
            self._start()
        return self

    def _start(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        count = MofNCompleteColumn() if self.total is not None else TextColumn("{task.completed} files")
        self._progress = Progress(
            TextColumn("checking"), BarColumn(), count, TimeElapsedColumn(),
            console=Console(stderr=True), transient=True,
        )
        self._progress.__enter__()
        self._task = self._progress.add_task("check", total=self.total, completed=self._done)

    def advance(self, files: int = 1) -> None:
        self._done += files
        if self._progress is not None:
            self._progress.advance(self._task, files)
        elif self.enabled and self._done >= PROGRESS_FILES:
            self._start()

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.__exit__(*exc)


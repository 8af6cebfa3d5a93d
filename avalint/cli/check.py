"""``avalint check``: check files and report the findings (SPEC §4).

The command reads its options into one frozen ``Request`` and runs it
(``run_once``, again on each change with ``--watch``): the settings resolved,
then with ``--fix`` the files fixed (``avalint.cli.fix``, ``avalint.workspace.fixing``), then the pipeline of
``avalint.workspace.pipeline`` (paths -> sources -> one ``FileReport`` each,
here, in worker processes with ``-j`` or on a Dask cluster) -> the baseline ->
one reporter -> the output: the same report whether files were fixed first or not.
Exit status: 0 when nothing at or above ``--fail-on`` remains, 1 when something
does, 2 when avalint could not do its job.
"""

from __future__ import annotations

import functools
import os
import shutil
import sys
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import click

from avalint.cli.baseline_options import baseline_options, open_baseline, settle
from avalint.cli.common import (
    EXIT_FAILURE,
    CommonOptions,
    Failure,
    baseline_scopes,
    default_paths,
    exit_status,
    jobs_option,
    limit_options,
    reporting_errors,
    resolve,
    shared_options,
    use_color,
    worker_count,
    write_report,
)
from avalint.cli.describe import describe, now
from avalint.core.diagnostics import Applicability
from avalint.reporting.reporters import (
    FORMATS,
    STATISTICS_FORMATS,
    Report,
    RuleInfo,
    baseline_note,
    cap_files,
    keep_for,
    omitted_note,
    pieces,
    printable,
)
from avalint.workspace.discovery import is_archive
from avalint.workspace.pipeline import SchedulerError, check_sources, kept

if TYPE_CHECKING:
    from avalint.reporting.baseline import Choice

# Formats with no room for a summary: what the baseline accepted goes to standard error.
HTML_THUMBNAILS = 200  # files with findings drawn in the html format, unless configured


@dataclass(frozen=True)
class Output:
    """How the report is written: the same options whether files were fixed first or not."""

    format: str | None  # --output-format (else the configuration's, else text)
    file: str | None  # -o
    statistics: bool
    exit_zero: bool
    html_thumbnails: int | None
    show_fixes: bool


@dataclass(frozen=True)
class Checking:
    """How the files are checked: the cache, the limits, where."""

    no_cache: bool
    cache_dir: str | None
    scheduler: str | None
    timeout: float | None
    max_memory: int | None


@dataclass(frozen=True)
class Fixing:
    """``--fix`` (fix, then report what remains), ``--fix-only`` (fix, report nothing of what remains)."""

    fix: bool = False
    only: bool = False
    exit_non_zero_on_fix: bool = False

    @property
    def wanted(self) -> bool:
        return self.fix or self.only


@dataclass(frozen=True)
class Request:
    """One ``avalint check`` as given: what a run (and every run of ``--watch``) does."""

    paths: tuple[str, ...]
    output: Output
    checking: Checking
    fixing: Fixing
    show_files: bool
    show_settings: bool
    baseline: Choice
    common: CommonOptions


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
@click.option("--exit-non-zero-on-fix", "exit_non_zero_on_fix", is_flag=True,
              help="With --fix or --fix-only: exit 1 when a file was fixed, even if nothing remains.")
@click.option("--show-fixes", "show_fixes", is_flag=True, help="List, per file, what `avalint fix` repairs.")
@click.option("--show-files", "show_files", is_flag=True, help="List the files the run would check, and stop.")
@click.option("--show-settings", "show_settings", is_flag=True,
              help="Show the settings in force for the first file, and where each came from, and stop.")
@click.option("--watch", "watch", is_flag=True,
              help="Check again whenever a named file or directory, or the configuration, changes (Ctrl-C stops).")
@click.option("--no-clear", "no_clear", is_flag=True, help="With --watch: keep the screen between runs.")
@click.option("--scheduler", "scheduler", metavar="ADDRESS",
              help="Check on the Dask cluster at ADDRESS (local: a LocalCluster of -j workers); needs avalint[dask].")
@baseline_options(writing=True)
@limit_options
@shared_options
@jobs_option
def check(paths, output_format, output, exit_zero, statistics, no_cache, cache_dir, html_thumbnails,
          fix, fix_only, exit_non_zero_on_fix, show_fixes, show_files, show_settings, watch, no_clear, scheduler,
          timeout, max_memory, baseline, common):
    """Check AVA files (and *.ava files under directories; - reads standard input)."""
    request = Request(
        paths=paths,
        output=Output(output_format, output, statistics, exit_zero, html_thumbnails, show_fixes),
        checking=Checking(no_cache, cache_dir, scheduler, timeout, max_memory),
        fixing=Fixing(fix, fix_only, exit_non_zero_on_fix),
        show_files=show_files, show_settings=show_settings, baseline=baseline, common=common,
    )
    with reporting_errors(common.verbose):
        if exit_non_zero_on_fix and not (fix or fix_only):
            raise Failure("--exit-non-zero-on-fix goes with --fix or --fix-only")
        if watch:
            # Imported here for start-up time: only this path needs it.
            from avalint.cli.watching import watch_and_check

            status = watch_and_check(functools.partial(run_once, request), paths or (".",), common,
                                     clear=not no_clear)
        else:
            status = run_once(request)
    raise click.exceptions.Exit(status)


def run_once(request: Request) -> int:
    """One run: plan (the settings, the files), fix first when asked, run the checks, write the report;
    the exit status."""
    started = now()
    run = resolve(request.common)
    output_format = request.output.format or run.config.output_format or "text"
    chosen = default_paths(request.paths, request.common)
    if request.show_files or request.show_settings:
        # Imported here for start-up time: only this path needs it.
        from avalint.cli.settings import show

        return show(run, chosen, request.checking.cache_dir, request.show_settings, request.output.format)
    _refuse(request, output_format)
    fixed = None
    if request.fixing.wanted:
        # Imported here for start-up time: only this path needs it.
        from avalint.cli.fix import fix_before_check, fix_files
        from avalint.workspace.fixing import FixFlags

        if "-" in chosen:  # a filter: the fixed bytes go to standard output, what remains to standard error
            flags = FixFlags(exit_non_zero_on_fix=request.fixing.exit_non_zero_on_fix)
            return fix_files(run, chosen, flags, request.baseline, fix_only=request.fixing.only)
        fixed = fix_before_check(run, chosen)
        if request.fixing.only:
            return fixed.status(request.fixing.exit_non_zero_on_fix, remaining_status=0)
    status = _check_and_report(run, request, output_format, chosen, started)
    return status if fixed is None else fixed.status(request.fixing.exit_non_zero_on_fix, remaining_status=status)


def _refuse(request: Request, output_format: str) -> None:
    """``Failure`` for options that ask for opposite things."""
    if request.fixing.wanted and (request.baseline.write or request.baseline.prune):
        raise Failure("--fix changes the files; write or prune the baseline in a run of its own")
    if request.output.statistics and output_format not in STATISTICS_FORMATS:
        raise Failure(
            f"--statistics shows counts instead of findings, in {', '.join(STATISTICS_FORMATS)} output; "
            f"--output-format {output_format} carries the findings themselves: use one or the other"
        )


def _check_and_report(run, request: Request, output_format: str, chosen: tuple[str, ...], started) -> int:
    common, output = request.common, request.output
    accepted = open_baseline(run, request.baseline)
    keep = _keep(run, request, output_format, accepted)
    sources, reports = _checked(run, request, output_format, chosen, keep)
    if not sources and common.quiet == 0:
        click.echo("avalint: warning: no .ava files found under the given paths", err=True)
    not_checked = _report_statuses(reports, common.verbose)
    outcome = settle(run, request.baseline, accepted, sources, reports, baseline_scopes(chosen, common))
    if outcome.written:
        return 0
    report = _report(run, request, output_format, (sources, reports), outcome, keep, started, accepted)
    _write_report(pieces(output_format, report), output.file, common.quiet)
    if output.show_fixes:
        _show_fixes(report)
    if FORMATS[output_format].summary_on_stderr and common.quiet == 0:
        for note in (baseline_note(report), omitted_note(report)):
            if note:
                click.echo(f"avalint: {note}", err=True)
    return EXIT_FAILURE if not_checked else exit_status(run, report.judged(), output.exit_zero)


def _report(run, request: Request, output_format: str, checked: tuple[list, list], outcome, keep, started,
            accepted):
    """The run's ``Report`` of the files ``checked`` (sources, reports): thumbnails, the baseline's
    outcome, the findings cap and the provenance, as the format asks."""
    sources, reports = checked
    output, shape = request.output, FORMATS[output_format]
    if shape.pictures:
        limit = output.html_thumbnails if output.html_thumbnails is not None else run.config.html_thumbnails
        _attach_thumbnails(run, sources, reports, HTML_THUMBNAILS if limit is None else limit)
    to_terminal = output.file in (None, "-") and _isatty(sys.stdout)
    report = build_report(run, reports, output_format, output.file, output.statistics, to_terminal)
    report.baseline, report.accepted, report.stale = outcome.shown_as, outcome.accepted, outcome.stale
    report.show_accepted = request.baseline.show_accepted
    report.max_findings = run.max_findings
    if run.max_findings is not None and keep is None:
        cap_files(report.files, run.max_findings)  # every finding was held, to match the baseline
    if shape.provenance:
        describe(run, sources, reports, report, started, None if accepted is None else accepted.path,
                 summaries=shape.summaries)
    return report


def _keep(run, request: Request, output_format: str, accepted):
    """What each file's report holds of its findings in full (``engine.Keep``; the rest are only counted),
    or None for all of them: a baseline matches every finding, and --show-fixes lists them."""
    choice = request.baseline
    every = bool(accepted is not None and accepted.entries) or choice.write or choice.prune
    return keep_for(output_format, statistics=request.output.statistics, max_findings=run.max_findings,
                    silent=request.common.quiet >= 2 and request.output.file in (None, "-"),
                    every=every or request.output.show_fixes)


def _checked(run, request: Request, output_format: str, chosen: tuple[str, ...], keep) -> tuple[list, list]:
    """The sources and their reports, checked as the options say."""
    checking, statistics = request.checking, request.output.statistics
    found = run.iter_sources(chosen, checking.cache_dir)
    # A URL's files and an archive's members are checked as their listing finds them, and the files
    # of a run on a cluster found while it starts; the others are all known first.
    streamed = checking.scheduler is not None or any("://" in path or is_archive(path) for path in chosen)
    sources: list = [] if streamed else list(found)
    shape = FORMATS[output_format]
    to_terminal = request.output.file in (None, "-") and _isatty(sys.stdout)
    show_progress = (
        request.common.quiet == 0
        and _isatty(sys.stderr)
        and (not shape.machine or not to_terminal)
    )
    try:
        reports = check_sources(
            run,
            kept(found, sources) if streamed else sources,
            jobs=worker_count(request.common.jobs),
            excerpts=shape.excerpts and not statistics,
            hashed=shape.hashed,
            progress=show_progress,
            cache=None if checking.no_cache else _cache(run, checking.cache_dir),
            limits=_limits(run, checking.timeout, checking.max_memory),
            scheduler=checking.scheduler,
            keep=keep,
        )
    except SchedulerError as error:
        raise Failure(str(error)) from None
    return sources, reports


def _write_report(text: Iterable[str], output: str | None, quiet: int) -> None:
    """The report, written a piece at a time (a large report is never whole in memory)."""
    if output in (None, "-") and quiet >= 2:
        return
    write_report(output, text)


def _show_fixes(report) -> None:
    """``--show-fixes``: per file, the findings ``avalint fix`` would repair, by code (on standard error)."""
    for file in report.files:
        counts = Counter(
            f"{d.code} {d.rule}" for d in file.diagnostics
            if d.fix is not None and (d.fix.applicability is Applicability.SAFE or report.unsafe_fixes)
        )
        if counts:
            listed = ", ".join(f"{name} x{count}" if count > 1 else name for name, count in sorted(counts.items()))
            click.echo(f"Would fix {printable(file.file)}: {listed}", err=True)


def _limits(run, timeout: float | None, max_memory: int | None):
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.isolation import Limits

    return Limits(timeout if timeout is not None else run.config.timeout, max_memory)


def _report_statuses(reports, verbose: bool) -> int:
    """One line on standard error per file that could not be checked (after its traceback with
    ``--verbose``); how many there were."""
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
    # Imported here for start-up time: only this path needs it.
    from avalint.cli.pictures import salvaged_bytes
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
            report.thumbnails = thumbnails_of(data, report.new, limit_pixels, salvage=salvaged_bytes)


def _cache(run, cache_dir: str | None):
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.cache import Cache

    return Cache(run.project_root, directory=run.cache_directory(cache_dir))


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, OSError, ValueError):
        return False


def rule_infos() -> dict:
    """Every rule's metadata for the reporters, by code."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    return {code: RuleInfo.of(entry) for code, entry in rules().items()}


def build_report(run, reports, output_format, output, statistics, to_terminal):
    # Imported here for start-up time: only this path needs it.
    from avalint._version import __version__

    stream = sys.stdout if output in (None, "-") else None
    width = shutil.get_terminal_size((100, 24)).columns if to_terminal else 100
    return Report(
        files=reports,
        rules=rule_infos(),
        color=FORMATS[output_format].color and use_color(run.common.color, stream),
        quiet=run.common.quiet,
        statistics=statistics,
        unsafe_fixes=run.unsafe_fixes,
        fail_on=run.fail_on,
        cwd=os.getcwd(),
        version=__version__,
        width=width,
        selected=tuple(sorted(run.selected)),
    )

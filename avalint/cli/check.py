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
from itertools import islice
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
    open_output,
    reporting_errors,
    resolve,
    shared_options,
    worker_count,
)
from avalint.cli.describe import PROVENANCE_FORMATS, describe, now
from avalint.reporting.reporters import FORMATS, MACHINE_FORMATS, STATISTICS_FORMATS
from avalint.workspace.discovery import is_archive
from avalint.workspace.pipeline import SchedulerError, check_sources

# Formats with no room for a summary: what the baseline accepted goes to standard error.
SUMMARY_ON_STDERR = frozenset({"json", "json-lines", "gitlab"})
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
@shared_options
@jobs_option
def check(paths, output_format, output, exit_zero, statistics, no_cache, cache_dir, html_thumbnails,
          fix, fix_only, show_fixes, show_files, show_settings, watch, scheduler, timeout, max_memory, baseline,
          common):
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
        if output_format in PROVENANCE_FORMATS:
            describe(run, sources, reports, report, started, None if accepted is None else accepted.path,
                     summaries=output_format == "report")
        from avalint.reporting.reporters import baseline_note, render

        text = render(output_format, report)
        if output in (None, "-"):
            if common.quiet < 2:
                echo(text, nl=False)
        else:
            with open_output(output) as stream:
                stream.write(text)
        if show_fixes:
            _show_fixes(report)
        if output_format in SUMMARY_ON_STDERR and common.quiet == 0 and baseline_note(report):
            click.echo(f"avalint: {baseline_note(report)}", err=True)
        return EXIT_FAILURE if not_checked else run.exit_status(report.new_diagnostics, exit_zero)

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

"""``avalint fix``: repair files and write the canonical form of what changed (SPEC §4, §7).

Files are fixed in place, atomically, and only when something changed; ``-``
reads standard input and writes the fixed bytes to standard output. ``--diff``
and ``--check`` write nothing. The command reads its options into ``FixFlags``
and runs ``avalint.workspace.fixing``, which does the work on each file; it
prints what that work says as it goes, then the findings left after fixing,
as ``avalint check`` prints them, and on standard error what was fixed and
how many unsafe fixes were held back.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass

import click

from avalint.cli.baseline_options import baseline_options, open_baseline, settle
from avalint.cli.common import (
    EXIT_FAILURE,
    EXIT_FINDINGS,
    CommonOptions,
    Failure,
    baseline_scopes,
    default_paths,
    echo,
    exit_status,
    jobs_option,
    reporting_errors,
    resolve,
    shared_options,
    use_color,
    worker_count,
)
from avalint.core.wording import plural
from avalint.reporting.reporters import FileReport, Report, pieces
from avalint.workspace.fixing import FixFlags, FixRefused, FixRun, Kind, Said, fix_all


@click.command("fix")
@click.argument("paths", nargs=-1, metavar="[PATH]...")
@shared_options
@click.option("--diff", is_flag=True, help="Show what would change, field by field, and write nothing.")
@click.option("--check", "check_only", is_flag=True, help="Write nothing; exit 1 if any file would change.")
@click.option(
    "-o",
    "--output",
    "output",
    metavar="FILE",
    help="Write the fixed file here (one input only; - for standard output).",
)
@click.option("--backup", is_flag=True, help="Keep the original of a file fixed in place as NAME.ava.orig.")
@click.option(
    "--exit-non-zero-on-fix",
    "exit_non_zero_on_fix",
    is_flag=True,
    help="Exit 1 when a file was fixed, even if nothing remains.",
)
@click.option(
    "--salvage",
    is_flag=True,
    help="Rebuild files that do not decode fully (cut, or a count corrupted) as NAME.salvaged.ava.",
)
@click.option("--in-place", "in_place", is_flag=True, help="With --salvage: replace the damaged file itself.")
@click.option("--output-format", "output_format", type=click.Choice(["concise", "json"]), default="concise",
              show_default=True, help="json: one object on standard output, what was fixed and what remains per file.")
@baseline_options(writing=False)
@jobs_option
def fix(paths, diff, check_only, output, backup, exit_non_zero_on_fix, salvage, in_place, output_format, baseline,
        common) -> None:
    """Repair AVA files: safe fixes by default, unsafe ones with --unsafe-fixes.

    PATH is a file, a directory (searched for *.ava) or - for standard input
    (the fixed bytes go to standard output). Without PATH, the current
    directory. A file that does not decode fully (AVA101-AVA104) is left
    untouched; --salvage rebuilds it from the records that survived and
    writes NAME.salvaged.ava beside it (-o FILE or --in-place elsewhere).
    """
    with reporting_errors(common.verbose):
        if in_place and not salvage:
            raise Failure("--in-place replaces a damaged file with what --salvage rebuilt; it needs --salvage")
        if in_place and (output is not None or diff or check_only):
            raise Failure(
                "--in-place writes the salvaged file over its input; it does nothing with -o, --diff or --check"
            )
        flags = FixFlags(diff, check_only, output, backup, exit_non_zero_on_fix, salvage, in_place,
                         as_json=output_format == "json")
        status = fix_files(resolve(common), default_paths(paths, common), flags, baseline)
    sys.exit(status)



def fix_files(run, paths, flags: FixFlags, baseline=None, fix_only: bool = False) -> int:
    """Fix the files and report what remains as ``fix`` does; ``fix_only`` (``check --fix-only``) reports
    nothing of what remains, and exits 0 but for ``--exit-non-zero-on-fix``."""
    _refuse_options(flags)
    if baseline is None:
        # Imported here for start-up time: only this path needs it.
        from avalint.reporting.baseline import Choice

        baseline = Choice()
    accepted = open_baseline(run, baseline)
    fixing = _fixed_all(run, paths, flags)
    return _finish(run, fixing, baseline, accepted, fix_only, flags.exit_non_zero_on_fix)


def fix_before_check(run, paths) -> FixedFiles:
    """``check --fix``: fix the files in place, saying which were fixed (on standard error); check then
    reports what remains in the format asked for."""
    fixing = _fixed_all(run, paths, FixFlags())
    if run.common.quiet == 0 and fixing.fixed_total:
        click.echo(f"{plural(fixing.fixed_total, 'finding')} fixed in {plural(fixing.changed_files, 'file')}.",
                   err=True)
    return FixedFiles(fixing.changed_files, fixing.fixed_total, fixing.failed)


@dataclass(frozen=True)
class FixedFiles:
    """What ``check --fix`` fixed: files, findings (as ``check`` counts them), failures."""

    files: int
    findings: int
    failed: int

    def status(self, exit_non_zero_on_fix: bool, remaining_status: int) -> int:
        """The run's exit status, ``remaining_status`` being that of what remains."""
        if self.failed:
            return EXIT_FAILURE
        if exit_non_zero_on_fix and self.files:
            return max(remaining_status, EXIT_FINDINGS)
        return remaining_status


def _fixed_all(run, paths, flags: FixFlags) -> FixRun:
    """Every file fixed (``avalint.workspace.fixing.fix_all``), with ``-j N`` N at a time, what the work on
    each says printed as it comes; ``Failure`` for inputs ``fix`` refuses."""
    try:
        return fix_all(run, paths, flags, _teller(run.common), jobs=worker_count(run.common.jobs))
    except FixRefused as error:
        raise Failure(str(error)) from None


def _refuse_options(flags: FixFlags) -> None:
    """``Failure`` for options that ask for opposite things."""
    output, diff, check_only, backup = flags.output, flags.diff, flags.check_only, flags.backup
    salvage, in_place = flags.salvage, flags.in_place
    if output is not None and (diff or check_only):
        raise Failure(
            f"-o {output} writes a file, but --{'diff' if diff else 'check'} writes nothing: use one or the other"
        )
    if backup and salvage and not in_place:
        raise Failure("--backup with --salvage keeps the damaged file when --in-place replaces it; add --in-place")
    if backup and (output is not None or diff or check_only):
        raise Failure(
            "--backup keeps the original of a file fixed in place; it does nothing with -o, --diff or --check"
        )


def _teller(common: CommonOptions):
    """What prints what the work on a file says (``Said``), where its kind goes: -q silences the notes,
    --verbose shows the tracebacks."""

    def tell(said: Said) -> None:
        kind, text = said.kind, said.text
        if kind is Kind.NOTE:
            if common.quiet == 0:
                click.echo(text, err=True)
        elif kind is Kind.ERROR:
            click.echo(text, err=True)
        elif kind is Kind.TRACEBACK:
            if common.verbose:
                sys.stderr.write(text)
        elif kind is Kind.DIFF:
            echo(text)
        elif kind is Kind.SALVAGE:
            click.echo(text)
        elif kind is Kind.OUT:
            echo(text, nl=False)
        else:  # Kind.ERR
            click.echo(text, err=True, nl=False)

    return tell


def _finish(run, fixing: FixRun, baseline, accepted, fix_only: bool, exit_non_zero_on_fix: bool) -> int:
    """What remains, the totals, and the exit status."""
    common = run.common
    # SPEC §8: accepted findings are repaired like any other, but only new ones remain.
    scopes = baseline_scopes(fixing.paths, common)
    outcome = settle(run, baseline, accepted, [s for s, _ in fixing.left], [r for _, r in fixing.left], scopes)
    remaining = [] if fix_only else [d for _, report in fixing.left for d in report.new]
    if fixing.as_json:
        echo(json.dumps(fixing.document(), indent=2, ensure_ascii=False))
    else:
        _print_findings(remaining, run, fixing.findings_to_stderr)
    if common.quiet == 0:
        if _nothing_to_fix(fixing, remaining):
            click.echo(f"nothing to fix in {plural(len(fixing.left), 'file')}.", err=True)
        _print_totals(
            remaining, fixing.fixed_total, fixing.changed_files, fixing.unsafe_total, fixing.dry, outcome.accepted
        )
        _print_salvaged(fixing)
    if fixing.failed:
        return EXIT_FAILURE
    status = max(exit_status(run, remaining), fixing.salvage_status)  # §9: 1 when records were dropped
    if (fixing.changed_files or fixing.salvaged) and (fixing.dry or exit_non_zero_on_fix):
        status = EXIT_FINDINGS
    return status


def _nothing_to_fix(fixing: FixRun, remaining: list) -> bool:
    """Nothing was (or would be) fixed or salvaged, nothing remains, nothing failed."""
    return not (fixing.fixed_total or remaining or fixing.unsafe_total or fixing.salvaged or fixing.failed)


def _print_salvaged(fixing: FixRun) -> None:
    if fixing.salvaged:
        verb = "would be salvaged" if fixing.dry else "salvaged"
        click.echo(f"{fixing.salvaged} damaged file{'s' if fixing.salvaged != 1 else ''} {verb}.", err=True)


def _print_findings(diagnostics, run, to_stderr: bool) -> None:
    """The findings left, as ``avalint check --output-format concise`` shows them (its summary is ours)."""
    if run.common.quiet >= 2 or not diagnostics:
        return
    files: dict[str, list] = {}
    for diagnostic in diagnostics:
        files.setdefault(diagnostic.file, []).append(diagnostic)
    stream = sys.stderr if to_stderr else sys.stdout
    report = Report(
        files=[FileReport(name, None, None, found) for name, found in files.items()],
        rules={},
        color=use_color(run.common.color, stream),
        quiet=1,
        unsafe_fixes=run.unsafe_fixes,
        fail_on=run.fail_on,
    )
    # A piece at a time: millions of findings left are never one string.
    for text in pieces("concise", report):
        if to_stderr:
            click.echo(text, err=True, nl=False)
        else:
            echo(text, nl=False)


def _print_totals(remaining, fixed: int, files: int, unsafe: int, dry: bool, accepted: int = 0) -> None:
    verb = "would be fixed" if dry else "fixed"
    left = len(remaining)
    if fixed or left:
        also = f" ({accepted} more accepted by the baseline)" if accepted else ""
        click.echo(f"{plural(fixed, 'finding')} {verb} in {plural(files, 'file')}; {left} remaining{also}.", err=True)
    if unsafe:
        # Like ruff: say how many were held back and how to get them, counted as `check` counts them.
        click.echo(
            f"{plural(unsafe, 'more finding')} fixable with `avalint fix --unsafe-fixes` (or unsafe-fixes = true).",
            err=True,
        )

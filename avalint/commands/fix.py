"""``avalint fix``: repair files and write the canonical form of what changed (SPEC §4, §7).

Files are fixed in place, atomically, and only when something changed; ``-``
reads standard input and writes the fixed bytes to standard output. ``--diff``
and ``--check`` write nothing. Findings left after fixing are printed like
``avalint check`` prints them; what was fixed, and how many unsafe fixes were
held back, goes to standard error.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import traceback
from collections import Counter

import click

from avalint.commands.baseline_options import baseline_options, open_baseline, settle
from avalint.commands.common import (
    EXIT_FAILURE,
    EXIT_FINDINGS,
    Failure,
    baseline_scopes,
    default_paths,
    echo,
    reporting_errors,
    resolve,
    shared_options,
)
from avalint.wording import plural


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
        status = _fix(
            default_paths(paths, common), diff, check_only, output, backup, exit_non_zero_on_fix, common, salvage,
            in_place, baseline, as_json=output_format == "json",
        )
    sys.exit(status)


def _fix(
    paths, diff, check_only, output, backup, exit_non_zero_on_fix, common, salvage=False, in_place=False,
    baseline=None, fix_only=False, as_json=False,
) -> int:
    """Fix the files; ``fix_only`` (``check --fix-only``) reports nothing of what remains, and exits 0;
    ``as_json`` (``--output-format json``) reports per file on standard output."""
    from avalint.engine import InternalError, unreadable
    from avalint.fixer import fix_bytes
    from avalint.reading import read_regular
    from avalint.reporters import printable
    from avalint.salvage import salvage_fix
    from avalint.writing import WriteError, snapshot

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
    run = resolve(common)
    if baseline is None:
        from avalint.baseline import Choice

        baseline = Choice()
    accepted = open_baseline(run, baseline)
    sources = run.sources(paths)
    archived = next((source for source in sources if source.member is not None), None)
    if archived is not None:
        where = getattr(archived.member, "archive", None) or archived.display
        raise Failure(f"fix writes files on disk, never into an archive or a URL ({where}): extract or copy "
                      "the files, fix them, and put them back")
    if output is not None and len(sources) != 1:
        raise Failure(f"-o {output} takes exactly one input file, but {len(sources)} were given")
    if backup and any(source.is_stdin for source in sources):
        raise Failure("--backup keeps the original of a file fixed in place; standard input has none")

    quiet = common.quiet
    excluded_stdin = "-" in paths and not any(source.is_stdin for source in sources)  # --force-exclude
    writes_data = not (diff or check_only) and (
        output == "-" or (output is None and (excluded_stdin or any(source.is_stdin for source in sources)))
    )
    # Standard output carries the fixed bytes or the diff; everything else then goes to stderr.
    findings_to_stderr = writes_data or diff
    if as_json and findings_to_stderr:
        raise Failure("--output-format json writes to standard output, which here carries the "
                      + ("diff" if diff else "fixed bytes"))
    applied: dict[str, list] = {}  # display -> the fixes applied (or that would be), for --output-format json
    stdout = sys.stdout.buffer

    def to_stdout(source) -> bool:
        return output == "-" or (output is None and source.is_stdin)

    def note(message: str) -> None:
        if quiet == 0:
            click.echo(message, err=True)

    from avalint.reporters import FileReport

    left: list[tuple] = []  # (source, FileReport of the findings that remain)
    failed = changed_files = fixed_total = unsafe_total = salvage_status = salvaged = 0
    if writes_data and excluded_stdin:
        _pass_through(sys.stdin.buffer.read(), stdout)  # a filter passes on what it was told to leave alone
    tree = os.path.realpath(run.root)
    for source in sources:
        name = source.display
        settings = run.settings_for(source)
        if source.error is not None:
            left.append((source, FileReport(name, source.path, None, unreadable(name, source.error, settings))))
            continue
        before = None
        try:
            if source.is_stdin:
                data = sys.stdin.buffer.read()
            else:
                data, info = read_regular(source.path, tree=source.tree)
                before = snapshot(source.path, data, info)
        except OSError as error:
            left.append((source, FileReport(name, source.path, None, unreadable(name, error, settings))))
            continue
        try:
            fixer = salvage_fix if salvage else fix_bytes
            result = fixer(data, settings, unsafe=run.unsafe_fixes_for(source), file=name, explain=diff)
        except InternalError as error:
            if common.verbose:
                traceback.print_exception(error, file=sys.stderr)
            click.echo(f"avalint: error: {printable(str(error))}; {printable(name)} was not written", err=True)
            failed += 1
            if to_stdout(source):
                _pass_through(data, stdout)
            continue
        left.append((source, FileReport(name, source.path, len(result.data), list(result.remaining))))
        unsafe_total += result.unsafe_available
        if result.salvage is not None:
            salvage_status = max(salvage_status, result.salvage.exit_status)
            try:
                written = _salvaged(
                    source, result, before, output, (diff, check_only), in_place, backup, note, source.tree or tree
                )
            except WriteError as error:
                click.echo(f"avalint: error: {printable(str(error))}", err=True)
                failed += 1
                left[-1] = _unwritten(source, data, settings)
                continue
            salvaged += written
            continue
        if result.refused:
            click.echo(f"{printable(name)}: {result.refused}", err=True)
        if result.changed:
            applied[name] = list(result.applied)
        if diff or check_only:
            if result.changed:
                changed_files += 1
                fixed_total += result.fixed
                if diff:
                    echo(render_diff(result))
                else:
                    note(f"Would fix {printable(name)}: {_summary(result)}")
            continue
        if result.refused:
            # Nothing is written to a file avalint cannot read to the end, not even a copy;
            # a filter (to standard output) passes it through unchanged.
            if to_stdout(source):
                _pass_through(data, stdout)
            continue
        try:
            if to_stdout(source):
                _pass_through(result.data, stdout)
            elif output is not None or result.changed:
                _write(source, result.data, data, before, output, backup, source.tree or tree)
        except WriteError as error:
            click.echo(f"avalint: error: {printable(str(error))}", err=True)
            failed += 1
            left[-1] = _unwritten(source, data, settings)
            continue
        if result.changed:
            changed_files += 1
            fixed_total += result.fixed
            note(f"Fixed {printable(name)}: {_summary(result)}")

    # SPEC §8: accepted findings are repaired like any other, but only new ones remain.
    scopes = baseline_scopes(paths, common)
    outcome = settle(run, baseline, accepted, [s for s, _ in left], [r for _, r in left], scopes)
    remaining = [] if fix_only else [d for _, report in left for d in report.new]
    if as_json:
        echo(json.dumps(_fix_document(left, applied, check_only), indent=2, ensure_ascii=False))
    else:
        _print_findings(remaining, run, findings_to_stderr)
    if quiet == 0:
        _print_totals(remaining, fixed_total, changed_files, unsafe_total, check_only or diff, outcome.accepted)
        if salvaged:
            verb = "would be salvaged" if check_only or diff else "salvaged"
            click.echo(f"{salvaged} damaged file{'s' if salvaged != 1 else ''} {verb}.", err=True)
    if failed:
        return EXIT_FAILURE
    status = max(run.exit_status(remaining), salvage_status)  # §9: 1 when records were dropped
    if (changed_files or salvaged) and (check_only or diff or exit_non_zero_on_fix):
        status = EXIT_FINDINGS
    return status


def _fix_document(left, applied: dict[str, list], dry: bool) -> dict:
    """``fix --output-format json``: per file what was fixed (or would be, with --check) and what remains."""
    files = []
    for _, report in left:
        fixes = applied.get(report.file, [])
        files.append({
            "file": report.file,
            "written": bool(fixes) and not dry,
            "fixed": [{"code": f.code, "rule": f.rule, "applicability": f.applicability.value, "count": f.count,
                       "description": f.description} for f in fixes],
            "remaining": [d.to_dict() for d in report.new],
        })
    return {
        "files": files,
        "fixed": sum(fix["count"] for file in files for fix in file["fixed"]),
        "remaining": sum(len(file["remaining"]) for file in files),
    }


def salvaged_name(path: str) -> str:
    """robot.ava -> robot.salvaged.ava, beside it (§9)."""
    stem = path[:-4] if path.lower().endswith(".ava") else path
    return f"{stem}.salvaged.ava"


def _salvaged(
    source, result, before, output, dry: tuple[bool, bool], in_place: bool, backup: bool, note, tree: str
) -> int:
    """Report one salvaged file and write it where asked (§9); the number of files written, or that
    would be with ``dry`` (--diff, --check): 0 or 1."""
    from avalint.reporters import printable
    from avalint.writing import write_new

    name = printable(source.display)
    report = result.salvage
    diff, check_only = dry
    if diff:
        click.echo(render_salvage(result))
    elif check_only:
        note(f"Would salvage {name}: {report.outcome}, keeping {report.kept.text()}")
    if diff or check_only:
        return int(result.refused is None)
    for line in report.lines():
        note(f"{name}: {printable(line)}")
    if result.refused:
        click.echo(f"{name}: {result.refused}; nothing was written", err=True)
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
    note(f"Salvaged {name} -> {printable(target)}: {report.outcome}, kept {report.kept.text()}")
    return 1


def render_salvage(result) -> str:
    """What salvage would keep and drop, written nowhere (--salvage --diff)."""
    from avalint.reporters import printable

    name = printable(result.file)
    report = result.salvage
    lines = [f"--- {name} ({len(result.original)} bytes, damaged)"]
    lines.append(
        f"+++ {name} (salvaged, {report.written} bytes)" if result.refused is None else f"+++ nothing: {result.refused}"
    )
    lines.extend(printable(line) for line in report.lines())
    return "\n".join(lines)


def _mode(before) -> int | None:
    """The permission bits of the file read (a ``writing.Snapshot``), or None."""
    import stat

    return None if before is None else stat.S_IMODE(before.info.st_mode)


def _write(source, fixed: bytes, original: bytes, before, output: str | None, backup: bool, tree: str) -> None:
    """Write the fixed bytes to ``-o`` or in place (with the backup first); ``WriteError`` if not."""
    from avalint.writing import WriteError, check_link, check_writable, write_atomic, write_backup, write_output

    if output is not None:
        write_output(output, fixed)
        return
    check_writable(source.path)  # no backup of a file that cannot be replaced
    check_link(source.path, tree)
    kept = write_backup(source.path, original, before.info) if backup else None
    try:
        write_atomic(source.path, fixed, expect=before)
    except WriteError:
        if kept is not None:
            with contextlib.suppress(OSError):
                os.unlink(kept)  # the file was not replaced: its backup would only be a stray copy
        raise


def _unwritten(source, data: bytes, settings) -> tuple:
    """A file whose fix could not be written keeps every finding, the fixable ones too: ``left``'s entry."""
    from avalint.engine import check_bytes
    from avalint.reporters import FileReport

    return source, FileReport(source.display, source.path, len(data), check_bytes(data, settings, source.display))


def _pass_through(data: bytes, stream) -> None:
    stream.write(data)
    stream.flush()


def _summary(result) -> str:
    counts: Counter[tuple[str, str]] = Counter()
    for applied in result.applied:
        counts[(applied.code, applied.rule)] += applied.count
    parts = [f"{code} {rule}" + (f" x{count}" if count > 1 else "") for (code, rule), count in sorted(counts.items())]
    return f"{plural(result.fixed, 'finding')} ({', '.join(parts)}); {len(result.original)} -> {len(result.data)} bytes"


def render_diff(result) -> str:
    """A readable account of what fixing would change: per fix, the findings, the fields, the sizes."""
    from avalint.reporters import printable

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


def _print_findings(diagnostics, run, to_stderr: bool) -> None:
    """The findings left, as ``avalint check --output-format concise`` shows them (its summary is ours)."""
    if run.common.quiet >= 2 or not diagnostics:
        return
    from avalint.reporters import FileReport, Report, render

    files: dict[str, list] = {}
    for diagnostic in diagnostics:
        files.setdefault(diagnostic.file, []).append(diagnostic)
    stream = sys.stderr if to_stderr else sys.stdout
    report = Report(
        files=[FileReport(name, None, None, found) for name, found in files.items()],
        rules={},
        color=run.use_color(stream),
        quiet=1,
        unsafe_fixes=run.unsafe_fixes,
        fail_on=run.fail_on,
    )
    text = render("concise", report)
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

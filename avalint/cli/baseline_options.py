"""The baseline options of ``check`` and ``fix`` and what a run does with the baseline (SPEC §8).

``@baseline_options`` adds ``--baseline FILE`` and ``--no-baseline`` (and, for
``check``, ``--write-baseline``, ``--prune-baseline`` and ``--show-accepted``);
the command gets them as one ``baseline: avalint.reporting.baseline.Choice`` argument.
``settle`` matches a run's reports against the baseline, writes it when asked,
and leaves the accepted findings out of the reports.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass

import click

from avalint.cli.common import Failure

_NAMES = ("baseline_file", "no_baseline", "write_baseline", "prune_baseline", "show_accepted")


def baseline_options(writing: bool):
    """The options; ``writing`` adds those that write or show (``check`` only)."""
    options = [
        click.option("--baseline", "baseline_file", metavar="FILE", type=click.Path(dir_okay=False),
                     help="The baseline of accepted findings [default: avalint-baseline.json in the project root, "
                          "used when it exists].",),
        click.option("--no-baseline", "no_baseline", is_flag=True, help="Ignore the baseline: every finding is new."),
    ]
    if writing:
        options += [
            click.option("--write-baseline", "write_baseline", is_flag=True,
                         help="Record every current finding of the checked files in the baseline and exit 0."),
            click.option("--prune-baseline", "prune_baseline", is_flag=True,
                         help="Drop the baseline entries whose findings are gone; add nothing."),
            click.option("--show-accepted", "show_accepted", is_flag=True,
                         help="Include the findings the baseline accepts, marked as accepted."),
        ]

    def decorate(command):
        @functools.wraps(command)
        def wrapper(*args, **kwargs):
            # Imported here for start-up time: only this path needs it.
            from avalint.reporting.baseline import Choice

            given = {name: kwargs.pop(name, False) for name in _NAMES}
            choice = Choice(
                path=given["baseline_file"] or None,
                disabled=given["no_baseline"],
                write=given["write_baseline"],
                prune=given["prune_baseline"],
                show_accepted=given["show_accepted"],
            )
            return command(*args, baseline=choice, **kwargs)

        for option in reversed(options):
            wrapper = option(wrapper)
        return wrapper

    return decorate


@dataclass
class Outcome:
    """What the baseline did to a run: for the report's summary and the exit status."""

    shown_as: str | None = None  # the baseline's name as reports show it; None without a baseline
    accepted: int = 0
    stale: int = 0
    written: bool = False


def open_baseline(run, choice):
    """The run's ``avalint.reporting.baseline.Baseline`` (None with --no-baseline); an invalid one is exit status 2."""
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting.baseline import BaselineError, open_for

    try:
        return open_for(run.config.baseline, run.project_root, choice)
    except BaselineError as error:
        raise Failure(str(error)) from None


def settle(run, choice, baseline, sources, reports, scopes) -> Outcome:
    """Match the reports against the baseline; write it (--write-baseline, --prune-baseline); filter the reports."""
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting import baseline as baselines

    if baseline is None:
        return Outcome()
    if not baseline.entries and not (choice.write or choice.prune):
        # Nothing to accept and nothing stale: every finding is new, as without a baseline.
        return Outcome(_shown(baseline.path))
    selections = [run.settings_for(source).selected for source in sources]
    checked = baselines.checked_files(baseline, reports, selections, scopes, run.selected)
    outcome = baselines.match(baseline, checked)
    shown_as = _shown(baseline.path)
    if choice.write or choice.prune:
        entries = outcome.rewritten(checked) if choice.write else outcome.pruned()
        _write(baseline.path, entries)
        if run.common.quiet == 0:
            # Imported here for start-up time: only this path needs it.
            from avalint.reporting.reporters import plural

            stale = len(outcome.stale)
            what = (f"recorded {plural(len(entries), 'accepted finding')}" if choice.write
                    else f"removed {stale} stale {'entry' if stale == 1 else 'entries'}; {len(entries)} left")
            click.echo(f"avalint: {shown_as}: {what}", err=True)
        if choice.write:
            return Outcome(shown_as, len(entries), 0, written=True)
        stale = 0
    else:
        stale = len(outcome.stale)
    baselines.apply(reports, outcome, choice.show_accepted)
    return Outcome(shown_as, outcome.accepted, stale)


def _write(path, entries) -> None:
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import WriteError
    from avalint.reporting.baseline import write

    try:
        write(path, entries)
    except WriteError as error:
        raise Failure(str(error)) from None


def _shown(path) -> str:
    relative = os.path.relpath(path)
    return path.as_posix() if relative.startswith("..") else relative.replace(os.sep, "/")

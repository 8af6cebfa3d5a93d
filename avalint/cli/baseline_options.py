"""The baseline options of ``check`` and ``fix``, and the baseline's work as the command line runs it (SPEC §8).

``@baseline_options`` adds ``--baseline FILE`` and ``--no-baseline`` (and, for
``check``, ``--write-baseline``, ``--prune-baseline`` and ``--show-accepted``);
the command gets them as one ``baseline: avalint.reporting.baseline.Choice`` argument.
``open_baseline`` and ``settle`` run ``avalint.workspace.baselines`` (match a
run's reports against the baseline, write it when asked, leave the accepted
findings out of the reports) and turn what stops them into exit status 2.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import click

from avalint.cli.common import Failure

if TYPE_CHECKING:
    from avalint.workspace.baselines import Outcome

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


def open_baseline(run, choice):
    """The run's ``avalint.reporting.baseline.Baseline`` (None with --no-baseline); an invalid one is exit status 2."""
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting.baseline import BaselineError
    from avalint.workspace import baselines

    try:
        return baselines.open_baseline(run, choice)
    except BaselineError as error:
        raise Failure(str(error)) from None


def settle(run, choice, baseline, sources, reports, scopes) -> Outcome:
    """``avalint.workspace.baselines.settle``: what it writes to the baseline said on standard error (unless
    -q), a baseline that cannot be written exit status 2."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import WriteError
    from avalint.workspace import baselines

    def say(line: str) -> None:
        if run.common.quiet == 0:
            click.echo(line, err=True)

    try:
        return baselines.settle(run, choice, baseline, sources, reports, scopes, say)
    except WriteError as error:
        raise Failure(str(error)) from None

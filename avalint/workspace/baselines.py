"""What a run does with the baseline (SPEC §8): open it, match the run's reports against it, write it
when asked, and leave the accepted findings out of the reports.

``avalint check`` and ``avalint fix`` both settle their reports here; their
options (``--baseline``, ``--no-baseline``, ``--write-baseline`` ...) are read
by ``avalint.cli.baseline_options`` into one ``avalint.reporting.baseline.Choice``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

from avalint.core.wording import plural
from avalint.reporting import baseline as baselines


@dataclass
class Outcome:
    """What the baseline did to a run: for the report's summary and the exit status."""

    shown_as: str | None = None  # the baseline's name as reports show it; None without a baseline
    accepted: int = 0
    stale: int = 0
    written: bool = False


def open_baseline(run, choice: baselines.Choice) -> baselines.Baseline | None:
    """The run's baseline (None with --no-baseline); ``BaselineError`` when it cannot be used."""
    return baselines.open_for(run.config.baseline, run.project_root, choice)


def settle(run, choice: baselines.Choice, baseline: baselines.Baseline | None, sources, reports, scopes,
           say: Callable[[str], None]) -> Outcome:
    """Match the reports against the baseline; write it (--write-baseline, --prune-baseline); filter the reports.

    ``say`` gets the line that tells what was written to the baseline; a baseline that cannot be
    written is ``avalint.core.errors.WriteError``."""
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
        baselines.write(baseline.path, entries)
        stale = len(outcome.stale)
        what = (f"recorded {plural(len(entries), 'accepted finding')}" if choice.write
                else f"removed {stale} stale {'entry' if stale == 1 else 'entries'}; {len(entries)} left")
        say(f"avalint: {shown_as}: {what}")
        if choice.write:
            return Outcome(shown_as, len(entries), 0, written=True)
        stale = 0
    else:
        stale = len(outcome.stale)
    baselines.apply(reports, outcome, choice.show_accepted)
    return Outcome(shown_as, outcome.accepted, stale)


def _shown(path) -> str:
    relative = os.path.relpath(path)
    return path.as_posix() if relative.startswith("..") else relative.replace(os.sep, "/")

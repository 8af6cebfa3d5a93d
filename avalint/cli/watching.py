"""``avalint check --watch``: check, then check again on every change (as ``ruff check --watch``).

Changes are reported by ``watchfiles`` (the optional extra ``avalint[watch]``):
an ``.ava`` file (any case) under the named paths, a configuration file there,
or a configuration file in use wherever it is (the project's, and the one closest
to each named path). Each run resolves the
configuration afresh, so an edited configuration applies at once; a run that
fails (say, an invalid configuration) is reported and the watch goes on.
Ctrl-C ends it cleanly, with the status of the last run.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable

import click

from avalint.cli.common import EXIT_FAILURE, CommonOptions, Failure
from avalint.workspace.config import CONFIG_NAMES, ConfigError, ConfigFinder, load_config
from avalint.workspace.discovery import SUFFIX


def watch_and_check(once: Callable[[], int], paths: Iterable[str], common: CommonOptions, clear: bool = True) -> int:
    """Run ``once`` now and after every relevant change until interrupted; the last run's status. With
    ``clear`` (unless ``--no-clear``), a terminal's screen is cleared before each run, as ruff does."""
    try:
        # Imported here for start-up time: only this path needs it.
        import watchfiles
    except ImportError:
        raise Failure("--watch needs the watchfiles package: pip install 'avalint[watch]'") from None
    targets = _targets(paths, common)
    if clear:
        click.clear()  # nothing unless standard output is a terminal
    status = _attempt(once)
    _say(common, "watching for changes (Ctrl-C stops)")
    try:
        relevant = _relevant_to(targets)
        for changes in watchfiles.watch(*targets, watch_filter=relevant, raise_interrupt=True):
            names = sorted({os.path.relpath(path) for _, path in changes})
            if clear:
                click.clear()
            _say(common, f"[{time.strftime('%H:%M:%S')}] changed: {', '.join(names)}; checking again")
            status = _attempt(once)
            _say(common, "watching for changes (Ctrl-C stops)")
    except KeyboardInterrupt:
        _say(common, "stopped watching")
    return status


def _targets(paths: Iterable[str], common: CommonOptions) -> list[str]:
    """What to watch: the named paths that exist (``-`` is not watched) and the configuration file."""
    named = [path for path in paths if path != "-" and os.path.exists(path)]
    targets = list(dict.fromkeys([*named, *([] if common.isolated else _configurations(named, common))]))
    if not targets:
        raise Failure("--watch: none of the named paths exists")
    return targets


def _configurations(named: list[str], common: CommonOptions) -> list[str]:
    """The configuration files a run uses wherever they are: ``--config``'s, else the project's
    and the one closest to each named path (SPEC §5 hierarchy; those below it are watched with it),
    each with the files it extends, whatever their names."""
    if common.config:
        found = [common.config] if os.path.exists(common.config) else []
    else:
        finder = ConfigFinder()
        found = []
        for start in (".", *named):
            try:
                config = finder.closest(start if os.path.isdir(start) else os.path.dirname(os.path.abspath(start)))
            except ConfigError:
                continue
            if config is not None:
                found.append(str(config))
    return [*found, *(str(extended) for path in found for extended in _extended(path))]


def _extended(path: str) -> tuple:
    """The files ``path`` extends (none when it cannot be read now: the run will say why)."""
    try:
        return load_config(path).extends
    except ConfigError:
        return ()


def _relevant_to(targets: list[str]) -> Callable[[object, str], bool]:
    """The watch filter: an ``.ava`` file, a configuration file by its name, or a watched file itself
    (an extended configuration may have any name)."""
    watched = {os.path.abspath(target) for target in targets}

    def relevant(change: object, path: str) -> bool:
        name = os.path.basename(path)
        return name.lower().endswith(SUFFIX) or name in CONFIG_NAMES or os.path.abspath(path) in watched

    return relevant


def _attempt(once: Callable[[], int]) -> int:
    """One run; a failure is printed (as the command would) and the watch goes on: a configuration
    that cannot be used is one too, wherever the run meets it (a nested one, once a file below it is)."""
    try:
        return once()
    except Failure as error:
        error.show()
        return EXIT_FAILURE
    except ConfigError as error:
        Failure(str(error)).show()
        return EXIT_FAILURE


def _say(common: CommonOptions, message: str) -> None:
    if common.quiet == 0:
        click.echo(f"avalint: {message}", err=True)

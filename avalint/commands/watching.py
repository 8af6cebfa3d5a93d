"""``avalint check --watch``: check, then check again on every change (as ``ruff check --watch``).

Changes are reported by ``watchfiles`` (the optional extra ``avalint[watch]``):
an ``.ava`` file (any case) under the named paths, a configuration file there,
or the configuration file in use wherever it is. Each run resolves the
configuration afresh, so an edited configuration applies at once; a run that
fails (say, an invalid configuration) is reported and the watch goes on.
Ctrl-C ends it cleanly, with the status of the last run.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable

import click

from avalint.commands.common import EXIT_FAILURE, CommonOptions, Failure
from avalint.config import CONFIG_NAMES, ConfigError, find_config
from avalint.discovery import SUFFIX


def watch_and_check(once: Callable[[], int], paths: Iterable[str], common: CommonOptions) -> int:
    """Run ``once`` now and after every relevant change until interrupted; the last run's status."""
    try:
        import watchfiles
    except ImportError:
        raise Failure("--watch needs the watchfiles package: pip install 'avalint[watch]'") from None
    targets = _targets(paths, common)
    status = _attempt(once)
    _say(common, "watching for changes (Ctrl-C stops)")
    try:
        for changes in watchfiles.watch(*targets, watch_filter=_relevant, raise_interrupt=True):
            names = sorted({os.path.relpath(path) for _, path in changes})
            _say(common, f"[{time.strftime('%H:%M:%S')}] changed: {', '.join(names)}; checking again")
            status = _attempt(once)
            _say(common, "watching for changes (Ctrl-C stops)")
    except KeyboardInterrupt:
        _say(common, "stopped watching")
    return status


def _targets(paths: Iterable[str], common: CommonOptions) -> list[str]:
    """What to watch: the named paths that exist (``-`` is not watched) and the configuration file."""
    targets = [path for path in paths if path != "-" and os.path.exists(path)]
    if not common.isolated:
        try:
            config = common.config or find_config()
        except ConfigError:
            config = None
        if config is not None and os.path.exists(config):
            targets.append(str(config))
    if not targets:
        raise Failure("--watch: none of the named paths exists")
    return targets


def _relevant(change, path: str) -> bool:
    name = os.path.basename(path)
    return name.lower().endswith(SUFFIX) or name in CONFIG_NAMES


def _attempt(once: Callable[[], int]) -> int:
    """One run; a failure is printed (as the command would) and the watch goes on."""
    try:
        return once()
    except Failure as error:
        error.show()
        return EXIT_FAILURE


def _say(common: CommonOptions, message: str) -> None:
    if common.quiet == 0:
        click.echo(f"avalint: {message}", err=True)

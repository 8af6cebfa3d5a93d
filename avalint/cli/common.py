"""Options shared by ``avalint check`` and ``avalint fix``, and how a command reports what stops it.

A command stacks ``@shared_options`` (and ``@jobs_option`` if it runs files in
parallel) and receives one ``common: CommonOptions`` argument; the options of
the declared settings (``avalint.workspace.settings``) are made from their
declaration (``setting_option``). ``resolve(common)`` turns it into a ``Run``,
the plan of ``avalint.workspace.planning`` (the files checked and each one's
settings, as the API's runs plan them too), with what it tells on stderr.
Everything that goes wrong while resolving or running is raised as ``Failure``
(exit status 2, one line on stderr) by ``reporting_errors``; a traceback is
printed only with ``--verbose``.

Kept light on purpose: importing this module imports click and the small config
and planning modules, never numpy or rich.
"""

from __future__ import annotations

import functools
import os
import sys
import traceback
from collections.abc import Iterable, Iterator
from contextlib import contextmanager

import click

from avalint.core.errors import ArgumentError
from avalint.workspace.config import ConfigError
from avalint.workspace.planning import CommonOptions, Messages, Run, plan
from avalint.workspace.settings import SETTINGS, Setting, flagged, output_formats

EXIT_OK, EXIT_FINDINGS, EXIT_FAILURE = 0, 1, 2
COLOR_CHOICES = ("auto", "always", "never")


class Failure(click.ClickException):
    """avalint could not do its job: one line on stderr, exit status 2 (SPEC §4)."""

    exit_code = EXIT_FAILURE

    def show(self, file=None) -> None:
        click.echo(f"avalint: error: {self.format_message()}", file=file or sys.stderr)


def _split(values: Iterable[str]) -> tuple[str, ...]:
    """``--select AVA1,AVA3 --select AVA5`` -> ("AVA1", "AVA3", "AVA5")."""
    return tuple(part.strip() for value in values for part in value.split(",") if part.strip())


def setting_option(setting: Setting):
    """The click option of a declared setting (``avalint.workspace.settings``), its value in the
    parameter named like the setting's ``Config`` field; None when not given."""
    flag = setting.flag
    assert flag is not None
    name, help_text = setting.attribute, f"{setting.help} [default: {setting.default_text}]"
    if flag.kind == "codes":
        help_text = f"{setting.help} Comma-separated or repeated. [default: {setting.default_text}]"
        return click.option(flag.name, name, multiple=True, metavar=flag.metavar, help=help_text)
    if flag.kind == "choice":
        return click.option(flag.name, name, type=click.Choice(flag.choices or output_formats()), default=None,
                            help=help_text)
    if flag.kind == "switch":
        return click.option(f"{flag.name}/--no-{flag.name[2:]}", name, default=None, help=help_text)
    if flag.kind == "on":
        return click.option(flag.name, name, is_flag=True, help=help_text)
    kinds = {"count": click.IntRange(min=0), "seconds": click.FloatRange(min=0, min_open=True), "text": None}
    return click.option(flag.name, name, type=kinds[flag.kind], default=None, metavar=flag.metavar, help=help_text)


_CODE_SETTINGS = tuple(s.attribute for s in flagged(shared=True) if s.flag is not None and s.flag.kind == "codes")

_INVOCATION = (
    click.option(
        "--config",
        "config",
        multiple=True,
        metavar="PATH | 'KEY = VALUE'",
        help="Use this configuration file instead of looking for one; or, given KEY = VALUE (TOML), set that key "
        "over the configuration (repeatable).",
    ),
    click.option("--isolated", is_flag=True, help="Ignore every configuration file."),
    click.option(
        "--color",
        "color",
        type=click.Choice(COLOR_CHOICES),
        default="auto",
        show_default=True,
        help="Color text output (auto honors NO_COLOR and FORCE_COLOR).",
    ),
    click.option("-q", "--quiet", count=True, help="Print findings only (-qq: print nothing)."),
    click.option(
        "-v", "--verbose", is_flag=True, help="Say which configuration is used; tracebacks on internal errors."
    ),
    click.option(
        "--stdin-filename",
        "stdin_filename",
        metavar="NAME",
        help="The name to report for standard input (-) and match against per-file-ignores.",
    ),
    click.option(
        "--files-from",
        "files_from",
        metavar="FILE",
        help="Also check the paths listed in FILE, one a line (- reads them from standard input).",
    ),
    click.option("-0", "--null", "null", is_flag=True, help="--files-from lists paths separated by NUL bytes."),
    click.option(
        "--changed-since",
        "changed_since",
        metavar="REV",
        help="Only the .ava files changed since REV's merge base with HEAD (working tree, untracked too).",
    ),
    click.option(
        "--shard",
        "shard",
        metavar="K/N",
        callback=lambda ctx, param, value: _shard(value),
        help="Only the K-th of N disjoint shares of the files (CI matrices).",
    ),
)
# The settings' own options (one per declared setting with a shared flag), then the invocation's.
_SHARED = (*(setting_option(setting) for setting in flagged(shared=True)), *_INVOCATION)
_SHARED_NAMES = (
    *(setting.attribute for setting in flagged(shared=True)),
    "config", "isolated", "color", "quiet", "verbose", "stdin_filename", "files_from", "null", "changed_since",
    "shard",
)


def _shard(value: str | None) -> tuple[int, int] | None:
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.selection import SelectionError, parse_shard

    if value is None:
        return None
    try:
        return parse_shard(value)
    except SelectionError as error:
        raise click.BadParameter(str(error).removeprefix(f"--shard {value}: ")) from None


def default_paths(paths: tuple[str, ...], common: CommonOptions) -> tuple[str, ...]:
    """The paths a command looks at: those given, else the working directory (none with --files-from)."""
    return paths or (() if common.files_from is not None else (".",))


def baseline_scopes(paths: tuple[str, ...], common: CommonOptions) -> tuple[str, ...]:
    """Where a file in the baseline that was not checked counts as gone: nowhere when --changed-since
    or --shard left files out on purpose (their entries stay as they are, SPEC §8)."""
    return () if common.changed_since is not None or common.shard is not None else paths


def shared_options(command):
    """Add the shared options; the command gets them as one ``common`` argument."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        given = {name: kwargs.pop(name) for name in _SHARED_NAMES}
        for name in _CODE_SETTINGS:
            given[name] = _split(given[name]) if given[name] else None
        for name in ("extend_select", "ignore", "extend_fixable", "unfixable"):
            given[name] = given[name] or ()
        given["force_exclude"] = bool(given["force_exclude"])
        given["config"], given["overrides"] = _config_arguments(given["config"])
        if "jobs" in kwargs:
            given["jobs"] = kwargs.pop("jobs")
        return command(*args, common=CommonOptions(**given), **kwargs)

    for option in reversed(_SHARED):
        wrapper = option(wrapper)
    return wrapper


def _config_arguments(values: tuple[str, ...]) -> tuple[str | None, tuple[str, ...]]:
    """``--config`` values: (the configuration file, the ``KEY = VALUE`` overrides). A value that names
    an existing file is a file; one holding ``=`` is an override (as ruff reads them)."""
    paths = [value for value in values if os.path.isfile(value) or "=" not in value]
    if len(paths) > 1:
        raise click.UsageError(f"--config names {len(paths)} files ({', '.join(paths)}); name one")
    return (paths[0] if paths else None), tuple(value for value in values if value not in paths)


def jobs_option(command):
    """``-j/--jobs N``: check N files at a time (0: one per CPU); put it below ``@shared_options``."""
    return click.option(
        "-j",
        "--jobs",
        "jobs",
        type=click.IntRange(min=0),
        default=1,
        show_default=True,
        help="Files to process at a time (0: one per CPU). Output order does not depend on it.",
    )(command)


def limit_options(command):
    """``--timeout SECONDS`` per file and ``--max-memory MB`` per worker (``avalint.workspace.isolation``)."""
    command = click.option(
        "--max-memory", "max_memory", type=click.IntRange(min=1), default=None, metavar="MB",
        help="Memory a worker may take beyond its start, in MB; a file past it is reported, not checked.",
    )(command)
    return setting_option(SETTINGS["timeout"])(command)


def worker_count(jobs: int) -> int:
    return (os.cpu_count() or 1) if jobs == 0 else jobs


def resolve(common: CommonOptions) -> Run:
    """The run the command line asks for (``avalint.workspace.planning.plan``); ``Failure`` on any error.

    With ``--verbose`` it says which configuration is used (and, as files below them
    are met, each nested one); warnings are printed as the run goes.
    """
    try:
        run = plan(common, messages=Messages(warning=_warn, verbose=_say if common.verbose else None,
                                             nested=_say_nested if common.verbose else None))
    except ConfigError as error:
        raise Failure(str(error)) from None
    if common.verbose:
        base = run.base
        where = "none (--isolated)" if common.isolated else (str(run.config.path) if run.config.path else "none found")
        extends = f" (extends {', '.join(map(str, base.extends))})" if base.extends else ""
        profiles = f"; profile {', '.join(run.config.in_force)}" if run.config.in_force else ""
        click.echo(
            f"avalint: configuration: {where}{extends}{profiles}; {len(run.selected)} of {len(run.catalog)} rules "
            "selected",
            err=True,
        )
    return run


def _say_nested(run: Run) -> None:
    """``--verbose``: a nested configuration taken up, for the files below its directory."""
    extends = f" (extends {', '.join(map(str, run.base.extends))})" if run.base.extends else ""
    click.echo(f"avalint: configuration: {run.config.path}{extends} for the files below {run.config.root}", err=True)


def exit_status(run: Run, diagnostics, exit_zero: bool = False) -> int:
    """0, or 1 when a finding is at or above ``fail-on`` (``Run.failing``) unless ``--exit-zero`` (SPEC §4)."""
    if exit_zero:
        return EXIT_OK
    return EXIT_FINDINGS if run.failing(diagnostics) else EXIT_OK


def use_color(choice: str, stream) -> bool:
    """--color: ``always``/``never`` as said; ``auto`` honors NO_COLOR, then FORCE_COLOR, then the terminal."""
    if choice == "always":
        return True
    if choice == "never":
        return False
    if os.environ.get("NO_COLOR"):
        return False
    force = os.environ.get("FORCE_COLOR")
    if force:
        return force.lower() not in ("0", "false", "no")
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except (OSError, ValueError):
        return False


def _warn(text: str) -> None:
    _say(f"warning: {text}")


def _say(text: str) -> None:
    from avalint.reporting.reporters import printable  # imported when needed: start-up time

    click.echo(f"avalint: {printable(text)}", err=True)


@contextmanager
def reporting_errors(verbose: bool) -> Iterator[None]:
    """Turn whatever stops a command into exit status 2 with a one-line message (SPEC §4).

    Configuration errors and avalint bugs (``engine.InternalError`` or any other
    exception) alike; click's own exits and usage errors pass through.
    """
    try:
        yield
    except (click.exceptions.ClickException, click.exceptions.Exit, click.exceptions.Abort, SystemExit):
        raise
    except KeyboardInterrupt:
        click.echo("avalint: interrupted", err=True)
        raise click.exceptions.Exit(130) from None
    except ConfigError as error:
        raise Failure(str(error)) from None
    except ArgumentError as error:  # arguments that do not go together (``--files-from -`` with ``-``)
        raise click.UsageError(str(error)) from None
    except BrokenPipeError:
        # A write that does not go through ``echo`` met a reader that went away:
        # end quietly, with status 2, since that output was not all delivered.
        _silence_stdout()
        raise click.exceptions.Exit(2) from None
    except Exception as error:  # noqa: BLE001 - a bug in avalint is exit status 2, never a finding
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.engine import InternalError

        if verbose:
            traceback.print_exception(error, file=sys.stderr)
        kind = "internal error" if isinstance(error, InternalError) else f"internal error ({type(error).__name__})"
        hint = "" if verbose else " (run with --verbose for the traceback)"
        message = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise Failure(f"{kind}: {message}{hint}") from None


def echo(text: str, nl: bool = True) -> None:
    """Print to standard output; a reader that goes away early (``avalint rules | head -1``)
    asked for no more, so the rest is dropped quietly and the run ends with the status it
    would have had (0 for ``rules``; 0 or 1 by the findings for ``check``)."""
    try:
        sys.stdout.write(text + "\n" if nl else text)  # as given: click.echo would strip colors from a pipe
        sys.stdout.flush()
    except BrokenPipeError:
        _silence_stdout()


def _silence_stdout() -> None:
    """Point standard output at /dev/null so that flushing it at exit cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def write_report(path: str | None, pieces: Iterable[str]) -> None:
    """A report, a piece at a time (never whole in memory), to ``-o FILE`` (UTF-8) or standard output.

    A file gets the whole report or stays as it was: the pieces go to a temporary file beside it, renamed
    over it at the end (``writing.write_output``: a FIFO or a device such as ``/dev/stdout`` directly),
    and a failure is one line, exit 2.
    """
    if path is None or path == "-":
        for piece in pieces:
            echo(piece, nl=False)
        sys.stdout.flush()
        return
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import WriteError, write_output

    try:
        write_output(path, (piece.encode("utf-8") for piece in pieces))
    except WriteError as error:
        raise Failure(f"could not write {path}: {getattr(error, 'reason', None) or error}") from None

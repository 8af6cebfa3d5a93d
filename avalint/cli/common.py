"""Options and configuration resolution shared by ``avalint check`` and ``avalint fix``.

A command stacks ``@shared_options`` (and ``@jobs_option`` if it runs files in
parallel) and receives one ``common: CommonOptions`` argument. ``resolve(common)``
turns it into a ``Run``: the configuration file in effect, the rules selected,
severities, rule options, ``fail-on`` and ``unsafe-fixes``, each with the command
line overriding the file (SPEC §5). That is the project's run (its configuration
found from the working directory, or ``--config``); each input then gets the run of
the configuration closest to its own directory (``Run.for_source``, the hierarchy of
SPEC §5; ``--config`` and ``--isolated`` turn it off), which keeps the project root
for the cache and the baseline. Everything that goes wrong while resolving or
running is raised as ``Failure`` (exit status 2, one line on stderr) by
``reporting_errors``; a traceback is printed only with ``--verbose``.

Kept light on purpose: importing this module imports click and the small config
and discovery modules, never numpy or rich.
"""

from __future__ import annotations

import functools
import io
import os
import sys
import traceback
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import click

from avalint.core.diagnostics import Severity
from avalint.workspace.config import (
    Config,
    ConfigError,
    ConfigFinder,
    Selection,
    check_selector,
    discover_config,
    load_config,
    relative_to_root,
    resolve_severity,
    select_rules,
)

if TYPE_CHECKING:
    from avalint.analysis.engine import Settings
    from avalint.analysis.options import Options
    from avalint.workspace.discovery import Source

EXIT_OK, EXIT_FINDINGS, EXIT_FAILURE = 0, 1, 2
CACHE_ENV = "AVALINT_CACHE_DIR"
COLOR_CHOICES = ("auto", "always", "never")
LEVELS = tuple(level.value for level in Severity)


class Failure(click.ClickException):
    """avalint could not do its job: one line on stderr, exit status 2 (SPEC §4)."""

    exit_code = EXIT_FAILURE

    def show(self, file=None) -> None:
        click.echo(f"avalint: error: {self.format_message()}", file=file or sys.stderr)


@dataclass(frozen=True)
class CommonOptions:
    """The command-line options shared by ``check`` and ``fix``, as given (None: not given)."""

    select: tuple[str, ...] | None = None
    extend_select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    config: str | None = None
    isolated: bool = False
    fail_on: str | None = None
    unsafe_fixes: bool | None = None
    color: str = "auto"
    quiet: int = 0
    verbose: bool = False
    stdin_filename: str | None = None
    force_exclude: bool = False
    files_from: str | None = None
    null: bool = False
    changed_since: str | None = None
    shard: tuple[int, int] | None = None
    jobs: int = 1
    profile: str | None = None


def _split(values: Iterable[str]) -> tuple[str, ...]:
    """``--select AVA1,AVA3 --select AVA5`` -> ("AVA1", "AVA3", "AVA5")."""
    return tuple(part.strip() for value in values for part in value.split(",") if part.strip())


_SHARED = (
    click.option(
        "--select",
        "select",
        multiple=True,
        metavar="CODES",
        help="Rules to check, replacing the configured set: codes or prefixes (AVA301, AVA3, ALL); "
        "comma-separated or repeated.",
    ),
    click.option(
        "--extend-select",
        "extend_select",
        multiple=True,
        metavar="CODES",
        help="Rules to check in addition to the configured set.",
    ),
    click.option("--ignore", "ignore", multiple=True, metavar="CODES", help="Rules not to check."),
    click.option(
        "--config",
        "config",
        metavar="PATH",
        type=click.Path(dir_okay=False),
        help="Use this configuration file instead of looking for one.",
    ),
    click.option("--isolated", is_flag=True, help="Ignore every configuration file."),
    click.option(
        "--fail-on",
        "fail_on",
        type=click.Choice(LEVELS),
        default=None,
        help="Lowest severity that makes the exit status 1 [default: error].",
    ),
    click.option(
        "--unsafe-fixes/--no-unsafe-fixes",
        "unsafe_fixes",
        default=None,
        help="Include fixes that change the model's content.",
    ),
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
        "--force-exclude",
        "force_exclude",
        is_flag=True,
        help="Apply `exclude` to the paths named on the command line too (as pre-commit names them).",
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
    click.option(
        "--profile",
        "profile",
        metavar="NAME",
        help="Lay this configuration profile over the others (strict is built in).",
    ),
)

_SHARED_NAMES = (
    "select",
    "extend_select",
    "ignore",
    "config",
    "isolated",
    "fail_on",
    "unsafe_fixes",
    "color",
    "quiet",
    "verbose",
    "stdin_filename",
    "force_exclude",
    "files_from",
    "null",
    "changed_since",
    "shard",
    "profile",
)


def _shard(value: str | None) -> tuple[int, int] | None:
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
        given["select"] = _split(given["select"]) if given["select"] else None
        given["extend_select"] = _split(given["extend_select"])
        given["ignore"] = _split(given["ignore"])
        if "jobs" in kwargs:
            given["jobs"] = kwargs.pop("jobs")
        return command(*args, common=CommonOptions(**given), **kwargs)

    for option in reversed(_SHARED):
        wrapper = option(wrapper)
    return wrapper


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
    return click.option(
        "--timeout", "timeout", type=click.FloatRange(min=0, min_open=True), default=None, metavar="SECONDS",
        help="Abandon a file that takes longer (status timeout, exit 2) [default: timeout, else none].",
    )(command)


def max_findings_option(command):
    """``--max-findings N``: the findings listed per file (glTF-Validator's ``maxIssues``); the rest counted."""
    return click.option(
        "--max-findings", "max_findings", type=click.IntRange(min=1), default=None, metavar="N",
        help="List at most N findings per file; count the others (the report says it is truncated).",
    )(command)


def worker_count(jobs: int) -> int:
    return (os.cpu_count() or 1) if jobs == 0 else jobs


@dataclass(frozen=True)
class Run:
    """A resolved invocation: what applies to every file, and how to get one file's ``Settings``.

    ``config`` is the configuration file with the profiles of the whole run laid over
    it (``profile =``, then ``--profile``); ``selected`` … ``unsafe_fixes`` are what
    they resolve to with the command line. A file that ``per-file-profiles`` picks
    profiles for gets them laid between ``profile =`` and ``--profile`` (SPEC §5).
    """

    config: Config
    catalog: tuple[str, ...]
    selected: frozenset[str]
    severity: dict[str, Severity]
    options: Options
    fail_on: Severity
    unsafe_fixes: bool
    common: CommonOptions
    base: Config = field(default_factory=Config)  # the file's own configuration, no profile laid over it
    command_line: Selection = Selection()
    unfixable: frozenset[str] = frozenset()  # the codes `fixable`/`unfixable` keep `fix` from repairing
    # Hierarchy (SPEC §5): each input gets the run of the configuration closest to its own
    # directory (``for_source``); off with --config and --isolated. A nested run keeps the
    # project root of the run it belongs to.
    hierarchical: bool = False
    project: Path | None = None
    _settings: dict = field(default_factory=dict, compare=False, repr=False)
    _fail_on_by_file: dict = field(default_factory=dict, compare=False, repr=False)
    _nested: dict = field(default_factory=dict, compare=False, repr=False)  # config path -> its Run
    _finder: ConfigFinder = field(default_factory=ConfigFinder, compare=False, repr=False)
    _by_directory: dict = field(default_factory=dict, compare=False, repr=False)  # directory -> its Run
    _absolute: dict = field(default_factory=dict, compare=False, repr=False)  # a file's directory -> abspath

    @property
    def root(self) -> Path:
        """The directory ``exclude`` and ``per-file-ignores`` globs are relative to."""
        return self.config.root

    @property
    def project_root(self) -> Path:
        """The project root (SPEC §5), where run-wide things live: the cache and the baseline.

        The directory of the configuration file found from the working directory
        (or named by ``--config``), else the working directory.
        """
        return self.project or self.config.root

    def for_directory(self, directory: str | None) -> Run:
        """The run of the configuration closest to ``directory`` (this one without a closer one)."""
        if not self.hierarchical or directory is None:
            return self
        known = self._by_directory.get(directory)
        if known is None:  # once per directory, however many files it holds
            known = self._by_directory[directory] = self._closest_run(directory)
        return known

    def _closest_run(self, directory: str) -> Run:
        path = self._finder.closest(directory)
        if path is None or path == self.config.path:
            return self
        nested = self._nested.get(path)
        if nested is None:
            try:
                base = load_config(path, self.catalog)
            except ConfigError as error:
                raise Failure(str(error)) from None
            nested = _run_of(base, self.common, self.catalog, self.command_line, project=self.project_root)
            self._nested[path] = nested
        return nested

    def for_source(self, source: Source) -> Run:
        """The run whose configuration applies to one input: the closest at or above its own directory."""
        if not self.hierarchical:  # one configuration for every input: no directory to work out
            return self
        if source.path is not None and "://" not in source.path:
            # Once per directory, not once per file: abspath(dirname(p)) is dirname(abspath(p)).
            parent = os.path.dirname(source.path)
            directory = self._absolute.get(parent)
            if directory is None:
                directory = self._absolute[parent] = os.path.abspath(parent)
            return self.for_directory(directory)
        return self.for_directory(_directory_of(source, self.common.stdin_filename))

    def cache_directory(self, given: str | None = None) -> Path:
        """Where the cache lives: ``--cache-dir``, else ``AVALINT_CACHE_DIR``, else ``.avalint_cache`` in the
        project root."""
        from avalint.workspace.cache import CACHE_DIR

        chosen = given or os.environ.get(CACHE_ENV)
        return Path(os.path.abspath(chosen)) if chosen else self.project_root / CACHE_DIR

    def unsafe_fixes_for(self, source: Source) -> bool:
        """Whether ``fix`` applies unsafe fixes to one input (its configuration's ``unsafe-fixes``)."""
        return self.for_source(source).unsafe_fixes

    def exclusion(self, directory: str, cache_dir: str | None = None) -> tuple[tuple[str, ...], Path]:
        """The exclude globs in force in ``directory`` and the directory they are relative to."""
        own = self.for_directory(directory)
        return own.excludes(cache_dir), own.root

    def excludes(self, cache_dir: str | None = None) -> tuple[str, ...]:
        """The globs discovery skips: ``exclude`` (else the defaults), ``extend-exclude`` and the cache directory."""
        from avalint.workspace.discovery import DEFAULT_EXCLUDES

        config = self.config
        patterns = (*(DEFAULT_EXCLUDES if config.exclude is None else config.exclude), *config.extend_exclude)
        cache = relative_to_root(self.cache_directory(cache_dir), self.root)
        return (*patterns, cache if os.path.isabs(cache) else "./" + cache)

    def sources(self, paths: Iterable[str], cache_dir: str | None = None) -> list:
        """The inputs named on the command line (``avalint.workspace.discovery.Source`` list), as
        ``--files-from``, ``--changed-since`` and ``--shard`` choose them."""
        return list(self.iter_sources(paths, cache_dir))

    def iter_sources(self, paths: Iterable[str], cache_dir: str | None = None) -> Iterator[Source]:
        """``sources`` one at a time, a URL's as its listing finds them (the rest is chosen first:
        a list, the changed files, a usage error end the run before anything is checked)."""
        from avalint.workspace import selection
        from avalint.workspace.discovery import iter_sources

        common, paths = self.common, tuple(paths)
        try:
            if common.files_from is not None:
                if common.files_from == "-" and "-" in paths:
                    raise click.UsageError(
                        "--files-from - reads the list from standard input, so - cannot be a path too"
                    )
                paths += tuple(selection.read_list(common.files_from, common.null))
            changed = None if common.changed_since is None else selection.changed_files(common.changed_since)
        except selection.SelectionError as error:
            raise Failure(str(error)) from None
        excludes = self.excludes(cache_dir)
        found: Iterable[Source]
        scope = functools.partial(self.exclusion, cache_dir=cache_dir) if self.hierarchical else None
        if changed is not None and common.files_from is None:
            found = selection.changed_sources(paths, changed, excludes, self.root, common.stdin_filename, scope)
        else:
            force_exclude = common.force_exclude or bool(self.config.force_exclude)
            gitignore = self.config.respect_gitignore is not False
            found = iter_sources(paths, excludes, self.root, common.stdin_filename, force_exclude, gitignore, scope)
            found = found if changed is None else selection.keep_changed(found, changed)
        return iter(found) if common.shard is None else selection.shard(found, *common.shard, self.project_root)

    def relative(self, source) -> str | None:
        """The input's path relative to the root, as globs see it (None for unnamed standard input)."""
        if source.path is None:
            if self.common.stdin_filename is None:
                return None
            return relative_to_root(self.common.stdin_filename, self.root)
        return relative_to_root(source.path, self.root)

    def ignored_for(self, source, config: Config | None = None) -> frozenset[str]:
        """The codes ``per-file-ignores`` turns off for one input."""
        config = config or self.config
        relative = self.relative(source) if config.per_file_ignores else None
        if relative is None:
            return frozenset()
        return config.ignored_for(relative, self.catalog)

    def profiles_for(self, source) -> tuple[str, ...]:
        """Every profile in force for one input, lowest first (SPEC §5 precedence)."""
        picked = self.base.profiles_for(self.relative(source)) if self.base.per_file_profiles else ()
        given = (self.base.profile, *picked, self.common.profile)
        return tuple(name for name in given if name is not None)

    def settings_for(self, source: Source) -> Settings:
        """The engine ``Settings`` for one input: those of its closest configuration (hierarchy),
        its profiles laid over, minus its per-file ignores."""
        own = self.for_source(source)
        if own is not self:
            settings = own.settings_for(source)
            fail_on = own._fail_on_by_file.get(source.display, own.fail_on)
            if fail_on is not self.fail_on:
                self._fail_on_by_file[source.display] = fail_on
            return settings
        return self._own_settings(source)

    def _own_settings(self, source: Source) -> Settings:
        from avalint.analysis.engine import Settings

        names = self.profiles_for(source)
        config = self.config if names == self.config.in_force else self.base.layered(names)
        ignored = self.ignored_for(source, config)
        settings = self._settings.get((names, ignored))
        if settings is None:
            if config is self.config:
                selected, severity, options = self.selected, self.severity, self.options
                unfixable = self.unfixable
            else:
                selected, severity, options, _, _ = _resolved(config, self.command_line, self.common, self.catalog)
                unfixable = _unfixable(config, self.catalog)
            settings = Settings(selected - ignored, dict(severity), options, unfixable)
            self._settings[(names, ignored)] = settings
        if config is not self.config and self.common.fail_on is None and config.fail_on is not None:
            self._fail_on_by_file[source.display] = config.fail_on
        return settings

    def failing(self, diagnostics) -> list:
        """The diagnostics at or above ``fail-on`` (info fails only with ``--fail-on info``).

        A file whose per-file profile sets ``fail-on`` is held to that.
        """
        by_file = self._fail_on_by_file
        return [d for d in diagnostics if d.severity.rank >= by_file.get(d.file, self.fail_on).rank]

    def exit_status(self, diagnostics, exit_zero: bool = False) -> int:
        if exit_zero:
            return EXIT_OK
        return EXIT_FINDINGS if self.failing(diagnostics) else EXIT_OK

    def use_color(self, stream) -> bool:
        return use_color(self.common.color, stream)


def _resolved(config: Config, command_line: Selection, common: CommonOptions, codes: tuple[str, ...]):
    """(selected, severity, options, fail_on, unsafe_fixes) of a layered configuration and the command line."""
    from avalint.analysis.registry import rules

    defaults = frozenset(code for code, entry in rules().items() if entry.rule.default_enabled)
    selected = select_rules((*config.selections, command_line), defaults, codes)
    fail_on = Severity(common.fail_on) if common.fail_on is not None else config.fail_on or Severity.ERROR
    unsafe_fixes = common.unsafe_fixes if common.unsafe_fixes is not None else bool(config.unsafe_fixes)
    return selected, resolve_severity(config.severity, codes), config.rule_options(), fail_on, unsafe_fixes


def _unfixable(config: Config, codes: tuple[str, ...]) -> frozenset[str]:
    """The codes ``fixable``/``unfixable`` keep ``fix`` from repairing."""
    return frozenset(code for code in codes if not config.fix_allowed(code))


def resolve(common: CommonOptions) -> Run:
    """The configuration in effect with the command line laid over it; ``Failure`` on any error.

    The run's own configuration is the project's (``--config``, else the one found from
    the working directory); without ``--config`` and ``--isolated`` each input then gets
    the one closest to its own directory (``Run.for_source``).
    """
    from avalint.analysis.registry import rules

    codes = tuple(rules())
    base = _project_config(common, codes)
    hierarchical = not (common.isolated or common.config)
    run = _run_of(base, common, codes, _command_line(common, codes), hierarchical=hierarchical)
    if common.verbose:
        where = "none (--isolated)" if common.isolated else (str(run.config.path) if run.config.path else "none found")
        profiles = f"; profile {', '.join(run.config.in_force)}" if run.config.in_force else ""
        click.echo(
            f"avalint: configuration: {where}{profiles}; {len(run.selected)} of {len(codes)} rules selected", err=True
        )
    return run


def _project_config(common: CommonOptions, codes: tuple[str, ...]) -> Config:
    """The project's configuration: none with ``--isolated``, ``--config``'s, else the one found."""
    if common.isolated and common.config:
        raise Failure("--config and --isolated exclude each other: --isolated reads no configuration file")
    try:
        if common.isolated:
            return Config(root=Path.cwd().resolve())
        if common.config:
            return load_config(common.config, codes)
        return discover_config(codes)
    except ConfigError as error:
        raise Failure(str(error)) from None


def _command_line(common: CommonOptions, codes: tuple[str, ...]) -> Selection:
    """The selection layer of ``--select``, ``--extend-select`` and ``--ignore``, validated."""

    def selectors(option: str, values: Iterable[str]) -> tuple[str, ...]:
        def fail(problem: str) -> Failure:
            return Failure(f"{option}: {problem}")

        return tuple(check_selector(value, codes, fail) for value in values)

    return Selection(
        select=None if common.select is None else selectors("--select", common.select),
        extend_select=selectors("--extend-select", common.extend_select),
        ignore=selectors("--ignore", common.ignore),
    )


def _run_of(
    base: Config,
    common: CommonOptions,
    codes: tuple[str, ...],
    command_line: Selection,
    project: Path | None = None,
    hierarchical: bool = False,
) -> Run:
    """The run of one configuration file with its profiles (``profile =``, ``--profile``) and the command line."""
    if common.profile is not None:
        try:
            base.named_profile(common.profile)
        except ConfigError as error:
            where = "" if base.path is None or str(error).startswith(str(base.path)) else f"{base.path}: "
            raise Failure(f"--profile: {where}{error}") from None
    config = base.layered(name for name in (base.profile, common.profile) if name is not None)
    selected, severity, options, fail_on, unsafe_fixes = _resolved(config, command_line, common, codes)
    if project is not None and common.verbose:
        click.echo(f"avalint: configuration: {config.path} for the files below {config.root}", err=True)
    return Run(
        config=config,
        catalog=codes,
        selected=selected,
        severity=severity,
        options=options,
        fail_on=fail_on,
        unsafe_fixes=unsafe_fixes,
        common=common,
        base=base,
        command_line=command_line,
        unfixable=_unfixable(config, codes),
        hierarchical=hierarchical,
        project=project,
    )


def _directory_of(source: Source, stdin_filename: str | None) -> str | None:
    """The directory whose configuration applies to an input (None: the project's).

    A file's own; an archive member's archive's; standard input's ``--stdin-filename``'s;
    a URL has none.
    """
    if source.path is None:
        return None if stdin_filename is None else os.path.dirname(os.path.abspath(stdin_filename))
    if "://" in source.path and not os.path.exists(source.path):
        return None
    return os.path.dirname(os.path.abspath(source.path))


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
    except BrokenPipeError:
        # A write that does not go through ``echo`` met a reader that went away:
        # end quietly, with status 2, since that output was not all delivered.
        _silence_stdout()
        raise click.exceptions.Exit(2) from None
    except Exception as error:  # noqa: BLE001 - a bug in avalint is exit status 2, never a finding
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


def open_output(path: str | None):
    """The stream a command writes its report to: ``-o FILE`` (UTF-8) or standard output.

    A file gets the whole report or stays as it was: the text is collected and
    written atomically when the block ends (``writing.write_output``: a FIFO or a
    device such as ``/dev/stdout`` directly), and a failure is one line, exit 2.
    """
    if path is None or path == "-":
        return _Borrowed(sys.stdout)
    return _Report(path)


class _Report:
    """A report for ``-o FILE``: text collected in memory, then written in one atomic step."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.text = io.StringIO(newline="\n")

    def __enter__(self):
        return self.text

    def __exit__(self, kind, *exc) -> None:
        if kind is not None:
            return
        from avalint.core.writing import WriteError, write_output

        try:
            write_output(self.path, self.text.getvalue().encode("utf-8"))
        except WriteError as error:
            raise Failure(f"could not write {self.path}: {getattr(error, 'reason', None) or error}") from None


class _Borrowed:
    """A stream used as a context manager without being closed (standard output)."""

    def __init__(self, stream) -> None:
        self.stream = stream

    def __enter__(self):
        return self.stream

    def __exit__(self, *exc) -> None:
        self.stream.flush()

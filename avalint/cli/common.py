"""Options and configuration resolution shared by ``avalint check`` and ``avalint fix``.

A command stacks ``@shared_options`` (and ``@jobs_option`` if it runs files in
parallel) and receives one ``common: CommonOptions`` argument; the options of
the declared settings (``avalint.workspace.settings``) are made from their
declaration (``setting_option``). ``resolve(common)`` turns it into a ``Run``:
the configuration file in effect (with ``--config "KEY = VALUE"`` laid over it),
the rules selected, severities, rule options, ``fail-on`` and ``unsafe-fixes``,
each with the command line overriding the file (SPEC §5), as
``avalint.workspace.config.resolve_settings`` resolves them for the API too.
That is the project's run (its configuration found from the working directory,
or ``--config``); each input then gets the run of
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
    Given,
    Resolution,
    Selection,
    check_selector,
    discover_config,
    load_config,
    profiles_in_force,
    relative_to_root,
    resolve_settings,
    with_overrides,
)
from avalint.workspace.settings import SETTINGS, Setting, flagged, output_formats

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
    overrides: tuple[str, ...] = ()  # --config "KEY = VALUE", in the order given
    fixable: tuple[str, ...] | None = None
    extend_fixable: tuple[str, ...] = ()
    unfixable: tuple[str, ...] = ()
    max_findings: int | None = None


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
    given: Given = Given()  # what the command line lays over every configuration
    defaults: frozenset[str] = frozenset()  # the rules on by default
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
    def max_findings(self) -> int | None:
        """The most findings reported per file (``--max-findings``, else the project's ``max-findings``;
        None: all). Run-wide: a nested configuration's is not read."""
        return self.common.max_findings if self.common.max_findings is not None else self.config.max_findings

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
                base = with_overrides(load_config(path, self.catalog), self.common.overrides, self.catalog)
            except ConfigError as error:
                raise Failure(str(error)) from None
            nested = _run_of(base, self.common, self.catalog, self.given, self.defaults, project=self.project_root)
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
        # Imported here for start-up time: only this path needs it.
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
        # Imported here for start-up time: only this path needs it.
        from avalint.workspace.discovery import DEFAULT_EXCLUDES

        config = self.config
        patterns = (*(DEFAULT_EXCLUDES if config.exclude is None else config.exclude), *config.extend_exclude)
        cache = relative_to_root(self.cache_directory(cache_dir), self.root)
        if cache in patterns and "/" not in cache:  # a name-only pattern skips it already, wherever it is
            return patterns
        return (*patterns, cache if os.path.isabs(cache) else "./" + cache)

    def sources(self, paths: Iterable[str], cache_dir: str | None = None) -> list:
        """The inputs named on the command line (``avalint.workspace.discovery.Source`` list), as
        ``--files-from``, ``--changed-since`` and ``--shard`` choose them."""
        return list(self.iter_sources(paths, cache_dir))

    def iter_sources(self, paths: Iterable[str], cache_dir: str | None = None) -> Iterator[Source]:
        """``sources`` one at a time, a URL's as its listing finds them (the rest is chosen first:
        a list, the changed files, a usage error end the run before anything is checked)."""
        # Imported here for start-up time: only this path needs it.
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
            found = iter_sources(paths, excludes, self.root, common.stdin_filename, force_exclude, gitignore, scope,
                                 archive_bytes=self.config.max_archive_bytes, notice=_warn,
                                 verbose=_say if common.verbose else None)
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
        return profiles_in_force(self.base, self.given, self.relative(source) if self.base.per_file_profiles else None)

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
        resolution = self.resolution_for(source)
        if resolution.fail_on is not self.fail_on:
            self._fail_on_by_file[source.display] = resolution.fail_on
        return resolution.settings

    def resolution_for(self, source: Source) -> Resolution:
        """What ``resolve_settings`` makes of this run's configuration for one input (not its closest)."""
        needs_path = self._settings.get("needs-path")
        if needs_path is None:
            needs_path = self._settings["needs-path"] = _names_paths(self.base)
        relative = self.relative(source) if needs_path else None
        try:
            return resolve_settings(self.base, self.given, self.defaults, self.catalog, relative, self._settings)
        except ConfigError as error:
            raise Failure(str(error)) from None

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


def _names_paths(config: Config) -> bool:
    """Whether a file's settings depend on its path: ``per-file-profiles`` or ``per-file-ignores``
    (the file's own, or a profile's)."""
    profiles = (config.named_profile(name) for name in config.profile_names())
    return bool(config.per_file_profiles or config.per_file_ignores or any(p.per_file_ignores for p in profiles))


def default_rules() -> frozenset[str]:
    """The codes of the rules on by default (``avalint.analysis.registry``)."""
    from avalint.analysis.registry import rules  # for start-up time: the registry imports every rule

    return frozenset(code for code, entry in rules().items() if entry.rule.default_enabled)


def resolve(common: CommonOptions) -> Run:
    """The configuration in effect with the command line laid over it; ``Failure`` on any error.

    The run's own configuration is the project's (``--config``, else the one found from
    the working directory); without ``--config`` and ``--isolated`` each input then gets
    the one closest to its own directory (``Run.for_source``).
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    codes = tuple(rules())
    base = _project_config(common, codes)
    hierarchical = not (common.isolated or common.config)
    run = _run_of(base, common, codes, _given(common, codes), default_rules(), hierarchical=hierarchical)
    if common.verbose:
        where = "none (--isolated)" if common.isolated else (str(run.config.path) if run.config.path else "none found")
        extends = f" (extends {', '.join(map(str, base.extends))})" if base.extends else ""
        profiles = f"; profile {', '.join(run.config.in_force)}" if run.config.in_force else ""
        click.echo(
            f"avalint: configuration: {where}{extends}{profiles}; {len(run.selected)} of {len(codes)} rules selected",
            err=True,
        )
    return run


def _project_config(common: CommonOptions, codes: tuple[str, ...]) -> Config:
    """The project's configuration: none with ``--isolated``, ``--config``'s, else the one found."""
    if common.isolated and common.config:
        raise Failure("--config and --isolated exclude each other: --isolated reads no configuration file")
    try:
        if common.isolated:
            config = Config(root=Path.cwd().resolve())
        elif common.config:
            config = load_config(common.config, codes)
        else:
            config = discover_config(codes)
        return with_overrides(config, common.overrides, codes)
    except ConfigError as error:
        raise Failure(str(error)) from None


def _given(common: CommonOptions, codes: tuple[str, ...]) -> Given:
    """What the command line lays over every configuration: the selection of ``--select``,
    ``--extend-select`` and ``--ignore``, ``--fixable`` …, validated, and the other flags."""

    def selectors(option: str, values: Iterable[str]) -> tuple[str, ...]:
        def fail(problem: str) -> Failure:
            return Failure(f"{option}: {problem}")

        return tuple(check_selector(value, codes, fail) for value in values)

    return Given(
        selection=Selection(
            select=None if common.select is None else selectors("--select", common.select),
            extend_select=selectors("--extend-select", common.extend_select),
            ignore=selectors("--ignore", common.ignore),
        ),
        fail_on=None if common.fail_on is None else Severity(common.fail_on),
        unsafe_fixes=common.unsafe_fixes,
        profile=common.profile,
        fixable=None if common.fixable is None else selectors("--fixable", common.fixable),
        extend_fixable=selectors("--extend-fixable", common.extend_fixable),
        unfixable=selectors("--unfixable", common.unfixable),
    )


def _run_of(
    base: Config,
    common: CommonOptions,
    codes: tuple[str, ...],
    given: Given,
    defaults: frozenset[str],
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
    memo: dict = {}
    try:
        resolution = resolve_settings(base, given, defaults, codes, None, memo)
    except ConfigError as error:
        raise Failure(str(error)) from None
    config = resolution.config
    if project is not None and common.verbose:
        extends = f" (extends {', '.join(map(str, base.extends))})" if base.extends else ""
        click.echo(f"avalint: configuration: {config.path}{extends} for the files below {config.root}", err=True)
    return Run(
        config=config,
        catalog=codes,
        selected=resolution.selected,
        severity=resolution.severity,
        options=resolution.options,
        fail_on=resolution.fail_on,
        unsafe_fixes=resolution.unsafe_fixes,
        common=common,
        base=base,
        command_line=given.selection,
        unfixable=resolution.unfixable,
        given=given,
        defaults=defaults,
        hierarchical=hierarchical,
        project=project,
        _settings=memo,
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

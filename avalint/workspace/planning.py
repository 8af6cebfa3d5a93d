"""The plan of a run: which files it checks and with which settings, for the command line and the API.

``plan(common)`` turns what a run is asked for (``CommonOptions``: the options
``avalint check``, ``fix`` … share, or what an API call says) into a ``Run``: the
configuration file in effect (with ``--config "KEY = VALUE"`` laid over it), the
rules selected, severities, rule options, ``fail-on`` and ``unsafe-fixes``, each
with the caller's choices (``Given``) overriding the file (SPEC §5), as
``avalint.workspace.config.resolve_settings`` resolves them. That is the
project's run (its configuration found from the working directory, or the one
named); each input then gets the run of the configuration closest to its own
directory (``Run.for_source``, the hierarchy of SPEC §5; a named configuration
and ``isolated`` turn it off), which keeps the project root for the cache and
the baseline. ``Run.iter_sources`` finds the inputs as every run does: the
excludes in force in each directory, ``.gitignore``, ``force-exclude``,
``max-archive-bytes``, ``--files-from``, ``--changed-since``, ``--shard``.

What cannot be used is a ``ConfigError`` (a path given with ``--files-from -``
an ``ArgumentError``), raised as the plan is made or, for a nested
configuration, when a file below it is first met; the command line reports
either as exit status 2. What a run tells as it goes (warnings, what ``-v``
says) goes to the ``Messages`` it is given.

Kept light on purpose: importing this module imports the small config module,
never the rules, numpy or rich.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from avalint.core.diagnostics import Severity
from avalint.core.errors import ArgumentError, ConfigError
from avalint.workspace.config import (
    Config,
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

if TYPE_CHECKING:
    from avalint.analysis.engine import Settings
    from avalint.analysis.options import Options
    from avalint.workspace.discovery import Source

CACHE_ENV = "AVALINT_CACHE_DIR"
Tell = Callable[[str], None]


@dataclass(frozen=True)
class Messages:
    """Where a run tells what it meets (None: nowhere): ``warning``, what it should warn of (archives a
    walk did not open, names an archive holds twice); ``verbose``, what ``-v`` says (a file met through
    a link); ``nested``, each nested configuration the run takes up, told its ``Run``."""

    warning: Tell | None = None
    verbose: Tell | None = None
    nested: Callable[[Run], None] | None = None


@dataclass(frozen=True)
class CommonOptions:
    """What a run is asked for, as given (None: not given): the command-line options shared by ``check``
    and ``fix`` (``avalint.cli.common.shared_options`` declares them), or what an API call says."""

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
    messages: Messages = field(default=Messages(), compare=False, repr=False)  # where it tells what it meets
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
            base = with_overrides(load_config(path, self.catalog), self.common.overrides, self.catalog)
            nested = _run_of(base, self.common, self.catalog, self.given, self.defaults, project=self.project_root,
                             messages=self.messages)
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
                    raise ArgumentError(
                        "--files-from - reads the list from standard input, so - cannot be a path too"
                    )
                paths += tuple(selection.read_list(common.files_from, common.null))
            changed = None if common.changed_since is None else selection.changed_files(common.changed_since)
        except selection.SelectionError as error:
            raise ConfigError(str(error)) from None
        excludes = self.excludes(cache_dir)
        found: Iterable[Source]
        scope = functools.partial(self.exclusion, cache_dir=cache_dir) if self.hierarchical else None
        if changed is not None and common.files_from is None:
            found = selection.changed_sources(paths, changed, excludes, self.root, common.stdin_filename, scope)
        else:
            force_exclude = common.force_exclude or bool(self.config.force_exclude)
            gitignore = self.config.respect_gitignore is not False
            found = iter_sources(paths, excludes, self.root, common.stdin_filename, force_exclude, gitignore, scope,
                                 archive_bytes=self.config.max_archive_bytes, notice=self.messages.warning,
                                 verbose=self.messages.verbose)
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
        return resolve_settings(self.base, self.given, self.defaults, self.catalog, relative, self._settings)

    def failing(self, diagnostics) -> list:
        """The diagnostics at or above ``fail-on`` (info fails only with ``--fail-on info``).

        A file whose per-file profile sets ``fail-on`` is held to that.
        """
        by_file = self._fail_on_by_file
        return [d for d in diagnostics if d.severity.rank >= by_file.get(d.file, self.fail_on).rank]


def _names_paths(config: Config) -> bool:
    """Whether a file's settings depend on its path: ``per-file-profiles`` or ``per-file-ignores``
    (the file's own, or a profile's)."""
    profiles = (config.named_profile(name) for name in config.profile_names())
    return bool(config.per_file_profiles or config.per_file_ignores or any(p.per_file_ignores for p in profiles))


def default_rules() -> frozenset[str]:
    """The codes of the rules on by default (``avalint.analysis.registry``)."""
    from avalint.analysis.registry import rules  # for start-up time: the registry imports every rule

    return frozenset(code for code, entry in rules().items() if entry.rule.default_enabled)


def plan(common: CommonOptions, given: Given | None = None, messages: Messages = Messages()) -> Run:
    """The run ``common`` asks for: the configuration in effect with ``given`` laid over it (None: what
    ``common``'s selection, ``fail_on`` … say); ``ConfigError`` for what cannot be used.

    The run's own configuration is the project's (``common.config``, else the one found from
    the working directory); without ``config`` and ``isolated`` each input then gets
    the one closest to its own directory (``Run.for_source``).
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    codes = tuple(rules())
    base = _project_config(common, codes)
    hierarchical = not (common.isolated or common.config)
    given = _given(common, codes) if given is None else given
    return _run_of(base, common, codes, given, default_rules(), hierarchical=hierarchical, messages=messages)


def _project_config(common: CommonOptions, codes: tuple[str, ...]) -> Config:
    """The project's configuration: none with ``--isolated``, ``--config``'s, else the one found."""
    if common.isolated and common.config:
        raise ConfigError("--config and --isolated exclude each other: --isolated reads no configuration file")
    if common.isolated:
        config = Config(root=Path.cwd().resolve())
    elif common.config:
        config = load_config(common.config, codes)
    else:
        config = discover_config(codes)
    return with_overrides(config, common.overrides, codes)


def _given(common: CommonOptions, codes: tuple[str, ...]) -> Given:
    """What the command line lays over every configuration: the selection of ``--select``,
    ``--extend-select`` and ``--ignore``, ``--fixable`` …, validated, and the other flags."""

    def selectors(option: str, values: Iterable[str]) -> tuple[str, ...]:
        def fail(problem: str) -> ConfigError:
            return ConfigError(f"{option}: {problem}")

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
    messages: Messages = Messages(),
) -> Run:
    """The run of one configuration file with its profiles (``profile =``, ``--profile``) and the command line;
    one with a ``project`` is a nested configuration's, told to ``messages.nested``."""
    if common.profile is not None:
        try:
            base.named_profile(common.profile)
        except ConfigError as error:
            where = "" if base.path is None or str(error).startswith(str(base.path)) else f"{base.path}: "
            raise ConfigError(f"--profile: {where}{error}") from None
    memo: dict = {}
    resolution = resolve_settings(base, given, defaults, codes, None, memo)
    run = Run(
        config=resolution.config,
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
        messages=messages,
        _settings=memo,
    )
    if project is not None and messages.nested is not None:
        messages.nested(run)
    return run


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



"""Configuration files and rule selection (SPEC §5).

A configuration is ``[tool.avalint]`` in ``pyproject.toml`` or the same keys at
the top of ``avalint.toml`` / ``.avalint.toml``. In one directory ``.avalint.toml``
comes first, then ``avalint.toml``, then ``pyproject.toml`` (which counts only when
it has a ``[tool.avalint]`` table). A file is checked with the closest one at or
above its own directory (``ConfigFinder``; the project's is the one found from the
working directory). ``extend = "path"`` lays a file over another one (``inherit``),
the paths of each relative to its own directory. Everything here is data in, data
out: no printing, and every problem is a ``ConfigError`` that names the key and the
file.

Selection follows ruff: ``select`` replaces the set, ``extend-select`` adds to
it, ``ignore`` removes from it; codes and prefixes (``AVA3``, ``AVA30``,
``AVA301``, ``ALL``) may be mixed, and within one layer (the file, then the
command line) the more specific selector wins, an ``ignore`` winning a tie.

Profiles: ``[profiles.NAME]`` tables hold any keys but those of ``NOT_IN_PROFILES``
and are parsed into a ``Config`` each; ``Config.layered(names)`` lays them over the
base (each profile a later selection layer, later options and levels winning).
The built-in ``strict`` profile is made from the configuration it is laid over.
"""

from __future__ import annotations

import functools
import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

from avalint.analysis.options import OPTIONS, InvalidOption, Options
from avalint.analysis.options import describe as _describe
from avalint.core.diagnostics import Severity
from avalint.core.errors import ConfigError

CONFIG_NAMES = (".avalint.toml", "avalint.toml", "pyproject.toml")

LEVELS = tuple(level.value for level in Severity)
_CODE = re.compile(r"AVA\d{0,3}\Z")


@dataclass(frozen=True)
class Selection:
    """One layer of rule selection, as written (already validated)."""

    select: tuple[str, ...] | None = None
    extend_select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()


@dataclass(frozen=True)
class Config:
    """A parsed configuration file (or the empty one: ``path`` None).

    ``root`` is the directory the globs of ``exclude`` and ``per-file-ignores``
    are relative to: the file's directory, or the working directory without one.
    """

    path: Path | None = None
    root: Path = field(default_factory=Path.cwd)
    selection: Selection = Selection()
    per_file_ignores: tuple[tuple[str, tuple[str, ...]], ...] = ()
    severity: tuple[tuple[str, Severity], ...] = ()
    fail_on: Severity | None = None
    unsafe_fixes: bool | None = None
    exclude: tuple[str, ...] | None = None  # None: discovery's default excludes
    extend_exclude: tuple[str, ...] = ()
    force_exclude: bool | None = None
    respect_gitignore: bool | None = None  # None: true
    output_format: str | None = None
    fixable: tuple[str, ...] | None = None  # selectors of the codes whose fixes apply (None: all)
    unfixable: tuple[str, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict)
    # option key -> where it was set, as a message names it ("pyproject.toml, profile mobile")
    option_sources: Mapping[str, str] = field(default_factory=dict)
    baseline: Path | None = None  # `baseline = "…"`, relative to the file's directory (SPEC §8)
    html_thumbnails: int | None = None  # files with findings the html report draws (default 200)
    timeout: float | None = None  # seconds a file may take before it is abandoned (check --timeout)
    max_archive_bytes: int | None = None  # bytes an archive may decompress (default: archives.MAX_ARCHIVE_BYTES)
    # Profiles: `profile = NAME`, the [profiles.NAME] tables (each a Config of its own
    # keys) and `per-file-profiles` (glob -> NAME); `layered` lays them over the base.
    profile: str | None = None
    profiles: Mapping[str, Config] = field(default_factory=dict)
    per_file_profiles: tuple[tuple[str, str], ...] = ()
    later_selections: tuple[Selection, ...] = ()  # those of the profiles laid over this one
    earlier_selections: tuple[Selection, ...] = ()  # those of the files this one extends, farthest first
    in_force: tuple[str, ...] = ()  # the profiles laid over the base, lowest first
    extends: tuple[Path, ...] = ()  # the files laid under this one (``extend``), resolved, nearest first

    @property
    def selections(self) -> tuple[Selection, ...]:
        """The selection layers, lowest first: the files it extends', the file's, then its profiles'
        in the order laid over."""
        return (*self.earlier_selections, self.selection, *self.later_selections)

    def ignored_for(self, relative_path: str, catalog: Iterable[str]) -> frozenset[str]:
        """The codes ``per-file-ignores`` turns off for a path relative to ``root``."""
        ignored: set[str] = set()
        for pattern, selectors in self.per_file_ignores:
            if glob_matches(pattern, relative_path):
                ignored.update(code for code in catalog if any(s == "ALL" or code.startswith(s) for s in selectors))
        return frozenset(ignored)

    def fix_allowed(self, code: str) -> bool:
        """Whether ``fixable``/``unfixable`` let ``avalint fix`` apply fixes of ``code`` (the more specific wins)."""
        chosen = _best(("ALL",) if self.fixable is None else self.fixable, code)
        return chosen >= 0 and chosen > _best(self.unfixable, code)

    def rule_options(self) -> Options:
        """The frozen options object the rules read (defaults for unset keys), with where each was set."""
        given = {OPTIONS[key].attribute: value for key, value in self.options.items()}
        return Options(**given, sources=tuple(sorted(self.option_sources.items())))

    def profile_names(self) -> tuple[str, ...]:
        """Every profile that can be picked: the file's, then the built-in ones it does not replace."""
        return (*self.profiles, *(name for name in BUILTIN_PROFILES if name not in self.profiles))

    def named_profile(self, name: str) -> Config:
        """Profile ``name`` (a user profile named like a built-in one replaces it); ConfigError when unknown."""
        if name in self.profiles:
            return self.profiles[name]
        if name == "strict":
            return self._strict()
        raise ConfigError(f"unknown profile {name!r}{_suggest(name, self.profile_names())}; {self._listing()}")

    def _listing(self) -> str:
        described = [f"{name} (built in)" if name not in self.profiles else name for name in self.profile_names()]
        return f"the profiles are {', '.join(described)}"

    def _strict(self) -> Config:
        """The built-in ``strict``: every rule (AVA214, AVA604 included), then the configuration's ignore."""
        ignored = tuple(code for layer in self.selections for code in layer.ignore)
        return Config(
            path=self.path, root=self.root, selection=Selection(select=("ALL",), ignore=ignored),
            fail_on=Severity.WARNING,
        )

    def layered(self, names: Iterable[str]) -> Config:
        """This configuration with the named profiles laid over it, in order (SPEC §5 profiles)."""
        result = self
        for name in names:
            layer = self.named_profile(name)
            result = replace(
                result,
                later_selections=(*result.later_selections, layer.selection),
                per_file_ignores=result.per_file_ignores + layer.per_file_ignores,
                severity=result.severity + layer.severity,  # later wins a tie (resolve_severity)
                fail_on=layer.fail_on if layer.fail_on is not None else result.fail_on,
                unsafe_fixes=layer.unsafe_fixes if layer.unsafe_fixes is not None else result.unsafe_fixes,
                exclude=layer.exclude or result.exclude,
                options={**result.options, **layer.options},
                option_sources={**result.option_sources, **layer.option_sources},
                in_force=(*result.in_force, name),
            )
        return result

    def profiles_for(self, relative_path: str | None) -> tuple[str, ...]:
        """The profiles ``per-file-profiles`` picks for a path relative to ``root`` (None: no path), in table order."""
        if relative_path is None:
            return ()
        return tuple(name for pattern, name in self.per_file_profiles if glob_matches(pattern, relative_path))


BUILTIN_PROFILES = ("strict",)


# -- finding and reading files ----------------------------------------------------


def _load_toml(path: Path) -> dict:
    """The TOML document in ``path``, read through ``avalint.core.reading`` (a FIFO, a device or a
    directory is refused, never read or waited on)."""
    import tomllib

    from avalint.core.reading import read_regular

    try:
        return tomllib.loads(read_regular(path)[0].decode("utf-8"))
    except OSError as error:
        raise ConfigError(f"{path}: cannot read the configuration: {error.strerror or error}") from error
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from error
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML (not UTF-8): {error}") from error


def _avalint_table(path: Path, document: dict) -> dict | None:
    """The avalint keys of a file: ``[tool.avalint]`` of a pyproject.toml, else the top level."""
    if path.name != "pyproject.toml":
        return document
    tool = document.get("tool")
    table = tool.get("avalint") if isinstance(tool, dict) else None
    if table is not None and not isinstance(table, dict):
        raise ConfigError(f"{path}: tool.avalint must be a table, not {type(table).__name__}")
    return table


def config_in(folder: Path) -> Path | None:
    """The configuration file of one directory, if it has one (``CONFIG_NAMES`` order)."""
    for name in CONFIG_NAMES:
        candidate = folder / name
        if not candidate.exists() or candidate.is_dir():  # a FIFO there is an error, not skipped
            continue
        if name == "pyproject.toml" and _avalint_table(candidate, _load_toml(candidate)) is None:
            continue
        return candidate
    return None


def find_config(start: Path | None = None) -> Path | None:
    """The closest configuration file at or above ``start`` (default: the working directory)."""
    directory = (start or Path.cwd()).resolve()
    for folder in (directory, *directory.parents):
        found = config_in(folder)
        if found is not None:
            return found
    return None


class ConfigFinder:
    """The closest configuration file at or above each directory asked about, each directory
    looked at once however many files a run finds in it or below it (SPEC §5: hierarchy)."""

    def __init__(self) -> None:
        self._known: dict[Path, Path | None] = {}  # by resolved directory
        self._asked: dict[str, Path | None] = {}  # by directory as asked (no resolving again)

    def closest(self, directory: str | os.PathLike) -> Path | None:
        asked = os.path.abspath(directory)
        if asked not in self._asked:
            self._asked[asked] = self._closest(Path(asked).resolve())
        return self._asked[asked]

    def _closest(self, folder: Path) -> Path | None:
        walked: list[Path] = []
        found: Path | None = None
        while True:
            if folder in self._known:
                found = self._known[folder]
                break
            walked.append(folder)
            found = config_in(folder)
            if found is not None or folder.parent == folder:
                break
            folder = folder.parent
        for seen in walked:
            self._known[seen] = found
        return found


def load_config(path: str | os.PathLike, catalog: Iterable[str] | None = None) -> Config:
    """Read and validate one configuration file (``--config PATH`` or the one found), with the
    files it extends (``extend = "…"``, relative to it)."""
    return _load(Path(path), catalog, ())


def _load(path: Path, catalog: Iterable[str] | None, chain: tuple[Path, ...]) -> Config:
    if not path.exists():
        if chain:
            raise ConfigError(f"{chain[-1]}: extend: no such configuration file {path}")
        raise ConfigError(f"{path}: no such configuration file")
    table = _avalint_table(path, _load_toml(path))
    if table is None:
        raise ConfigError(f"{path}: has no [tool.avalint] table")
    return parse_config(table, path, catalog, chain)


def discover_config(catalog: Iterable[str] | None = None, start: Path | None = None) -> Config:
    """The configuration in effect for a run in ``start`` (the empty one when none is found)."""
    path = find_config(start)
    if path is None:
        return Config(root=(start or Path.cwd()).resolve())
    return load_config(path, catalog)


# -- validation -------------------------------------------------------------------

Fail = Callable[[str, str], ConfigError]  # fail(key, problem): the error naming the key and the file
Problem = Callable[[str], Exception]  # fail(problem): the error to raise, naming what is wrong where


def _selectors(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> tuple[str, ...]:
    listed = _string_list(value, lambda problem: fail(key, problem))
    return tuple(check_selector(item, codes, lambda problem: fail(key, problem)) for item in listed)


def _per_file_ignores(
    key: str, value: Any, fail: Fail, codes: tuple[str, ...]
) -> tuple[tuple[str, tuple[str, ...]], ...]:
    if not isinstance(value, dict):
        raise fail(key, f"must be a table of glob = [codes], not {_describe(value)}")
    return tuple((glob, _selectors(f"{key}.{_quote_key(glob)}", items, fail, codes)) for glob, items in value.items())


def _severity(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> tuple[tuple[str, Severity], ...]:
    if not isinstance(value, dict):
        raise fail(key, f"must be a table of code = level, not {_describe(value)}")
    found = []
    for code, level in value.items():
        problem = functools.partial(fail, f"{key}.{_quote_key(code)}")
        found.append((check_selector(code, codes, problem), _level(level, problem)))
    return tuple(found)


def _fail_on(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> Severity:
    return _level(value, lambda problem: fail(key, problem))


def _boolean(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> bool:
    if not isinstance(value, bool):
        raise fail(key, f"must be true or false, not {_describe(value)}")
    return value


def _strings(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> tuple[str, ...]:
    return _string_list(value, lambda problem: fail(key, problem))


def _path(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> str:
    if not isinstance(value, str) or not value.strip():
        raise fail(key, f"must be the path of a file, relative to this one, not {_describe(value)}")
    return value


def _count(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> int:
    if type(value) is not int or value < 0:
        raise fail(key, f"must be a whole number, 0 or more, not {_describe(value)}")
    return value


def _seconds(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> float:
    if type(value) not in (int, float) or not value > 0 or value == float("inf"):
        raise fail(key, f"must be a number of seconds above 0, not {_describe(value)}")
    return float(value)


def _output_format(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> str:
    from avalint.reporting.reporters import FORMATS

    if value not in FORMATS:
        raise fail(key, f"must be one of {', '.join(FORMATS)}, not {_describe(value)}")
    return value


def _option(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> Any:
    return check_option(key, value, lambda problem: fail(key, problem))


# The keys a configuration table may hold, each with the function that checks and
# normalizes its value: ``parse(key, value, fail, catalog)``. A new key is one entry
# here (and, if a command reads it, a field of ``Config`` filled in ``_config``).
KEY_PARSERS: dict[str, Callable[[str, Any, Fail, tuple[str, ...]], Any]] = {
    "select": _selectors,
    "ignore": _selectors,
    "extend-select": _selectors,
    "per-file-ignores": _per_file_ignores,
    "severity": _severity,
    "fail-on": _fail_on,
    "unsafe-fixes": _boolean,
    "exclude": _strings,
    "extend-exclude": _strings,
    "extend-ignore": _selectors,
    "extend-per-file-ignores": _per_file_ignores,
    "force-exclude": _boolean,
    "respect-gitignore": _boolean,
    "output-format": _output_format,
    "fixable": _selectors,
    "unfixable": _selectors,
    "baseline": _path,
    "html-thumbnails": _count,
    "timeout": _seconds,
    "max-archive-bytes": _count,
    **{key: _option for key in OPTIONS},
}
KEYS = tuple(KEY_PARSERS)
# Keys of the file's own table only: a profile cannot pick or define profiles.
PROFILE_KEYS = ("profile", "profiles", "per-file-profiles")
NOT_IN_PROFILES = ("extend", *PROFILE_KEYS)


def parse_table(
    table: Mapping[str, Any], fail: Fail, codes: tuple[str, ...], keys: Iterable[str] = KEYS
) -> dict[str, Any]:
    """key -> checked value for every key of ``table``; an unknown key is an error listing ``keys``."""
    keys = tuple(keys)
    for key in table:
        if key not in keys:
            raise fail(key, f"unknown key{_suggest(key, keys)}; the keys are {', '.join(keys)}")
    return {key: KEY_PARSERS[key](key, value, fail, codes) for key, value in table.items()}


def parse_config(
    table: Mapping[str, Any], path: Path, catalog: Iterable[str] | None = None, chain: tuple[Path, ...] = ()
) -> Config:
    """Validate the keys of one file; every error names the key and the file.

    The steps: the file's own keys, its profiles, the file it extends (laid under it),
    then the profiles it picks (which may be those of the file it extends).
    ``chain``: the files that extend this one, outermost first (a cycle is an error).
    """
    codes = tuple(catalog) if catalog is not None else _catalog()
    fail = _failing(path)
    own = {key: value for key, value in table.items() if key not in NOT_IN_PROFILES}
    config = _config(parse_table(own, fail, codes, (*KEYS, *NOT_IN_PROFILES)), path)
    config = replace(config, profiles=_profiles(table.get("profiles", {}), fail, codes, path))
    if "extend" in table:
        target = _extend_target(table["extend"], path, fail, chain)
        parent = _load(target, codes, (*chain, path.resolve()))
        config = replace(inherit(parent, config, frozenset(table)), extends=(target, *parent.extends))
    return _with_profile_choice(config, table, fail)


def _failing(path: Path) -> Fail:
    """The ``fail(key, problem)`` of one file: the error names the file and the key (as written in it)."""
    prefix = "tool.avalint." if path.name == "pyproject.toml" else ""

    def fail(key: str, problem: str) -> ConfigError:
        return ConfigError(f"{path}: {prefix}{key}: {problem}")

    return fail


def _with_profile_choice(config: Config, table: Mapping[str, Any], fail: Fail) -> Config:
    """``per-file-profiles`` and ``profile``, checked against the profiles there are."""
    per_file = config.per_file_profiles
    if "per-file-profiles" in table:
        per_file = _per_file_profiles(table["per-file-profiles"], fail, config)
    profile = config.profile
    if "profile" in table:
        profile = _profile_name("profile", table["profile"], fail, config)
    return replace(config, profile=profile, per_file_profiles=per_file)


def _extend_target(value: Any, path: Path, fail: Fail, chain: tuple[Path, ...]) -> Path:
    """The file ``extend`` names, relative to ``path``'s directory; a cycle is an error naming the files."""
    target = (path.resolve().parent / _path("extend", value, fail, ())).resolve()
    if target in (*chain, path.resolve()):
        cycle = " -> ".join(source_label(link) for link in (*chain, path.resolve(), target))
        raise fail("extend", f"the files extend each other in a cycle: {cycle}")
    return target


def inherit(parent: Config, child: Config, given: frozenset[str]) -> Config:
    """``child`` (whose table has the keys ``given``) laid over ``parent``, the file it extends
    (ruff's ``extend``), the parent's globs re-anchored at the child's directory.

    A key the child sets replaces the parent's (``exclude``, ``per-file-ignores``,
    ``per-file-profiles``, ``profile``, ``fail-on`` …); the ``extend-…`` keys,
    ``unfixable``, ``severity``, the options and the profiles add to the parent's;
    the parent's selection is a layer below the child's.
    """
    rebase = functools.partial(_rebase, start=parent.root, end=child.root)

    def chosen(key: str, own: Any, inherited: Any) -> Any:
        return own if key in given else inherited

    return replace(
        child,
        earlier_selections=(*parent.earlier_selections, parent.selection),
        per_file_ignores=(
            *chosen("per-file-ignores", (), tuple((rebase(g), codes) for g, codes in parent.per_file_ignores)),
            *child.per_file_ignores,
        ),
        severity=parent.severity + child.severity,  # the child's win ties (resolve_severity)
        exclude=chosen("exclude", child.exclude, parent.exclude and tuple(map(rebase, parent.exclude))),
        extend_exclude=(*map(rebase, parent.extend_exclude), *child.extend_exclude),
        options={**parent.options, **child.options},
        option_sources={**parent.option_sources, **child.option_sources},
        unfixable=(*parent.unfixable, *child.unfixable),
        profiles={**{name: _rebased(profile, child.root) for name, profile in parent.profiles.items()},
                  **child.profiles},
        per_file_profiles=tuple((rebase(g), name) for g, name in parent.per_file_profiles),
        profile=parent.profile,
        **{
            name: getattr(parent, name) if getattr(child, name) is None else getattr(child, name)
            for name in _REPLACED
        },
    )


_REPLACED = (
    "fail_on", "unsafe_fixes", "force_exclude", "respect_gitignore", "output_format", "fixable", "baseline",
    "html_thumbnails", "timeout", "max_archive_bytes",
)


def _rebased(profile: Config, root: Path) -> Config:
    """A profile of an extended file, its globs re-anchored at ``root`` (the file that extends it)."""
    rebase = functools.partial(_rebase, start=profile.root, end=root)
    return replace(
        profile,
        root=root,
        per_file_ignores=tuple((rebase(glob), codes) for glob, codes in profile.per_file_ignores),
        exclude=profile.exclude and tuple(map(rebase, profile.exclude)),
    )


def _rebase(pattern: str, start: Path, end: Path) -> str:
    """A glob anchored at ``start`` as one anchored at ``end`` (a name-only glob matches anywhere)."""
    stripped = pattern.strip()
    if "/" not in stripped.rstrip("/") or start == end:
        return pattern
    stripped = stripped.strip("/").removeprefix("./")
    return f"{Path(os.path.relpath(start, end)).as_posix()}/{stripped}"


def _profiles(value: Any, fail: Fail, codes: tuple[str, ...], path: Path) -> dict[str, Config]:
    if not isinstance(value, dict) or not all(isinstance(table, dict) for table in value.values()):
        raise fail("profiles", f"must be a table of [profiles.NAME] tables, not {_describe(value)}")
    profiles = {}
    for name, table in value.items():
        key = f"profiles.{_quote_key(name)}"

        def inner(sub: str, problem: str, key: str = key) -> ConfigError:
            return fail(f"{key}.{sub}", problem)

        for sub in table:
            if sub in NOT_IN_PROFILES:
                raise inner(sub, "a profile cannot hold this key; it belongs to the top of the configuration")
        config = _config(parse_table(table, inner, codes), path, f"{source_label(path)}, profile {name}")
        profiles[name] = config
    return profiles


def _profile_name(key: str, value: Any, fail: Fail, config: Config) -> str:
    if not isinstance(value, str):
        raise fail(key, f"must be the name of a profile, not {_describe(value)}")
    try:
        config.named_profile(value)
    except ConfigError as error:
        raise fail(key, str(error)) from None
    return value


def _per_file_profiles(value: Any, fail: Fail, config: Config) -> tuple[tuple[str, str], ...]:
    if not isinstance(value, dict):
        raise fail("per-file-profiles", f"must be a table of glob = profile name, not {_describe(value)}")
    return tuple(
        (glob, _profile_name(f"per-file-profiles.{_quote_key(glob)}", name, fail, config))
        for glob, name in value.items()
    )


def source_label(path: Path) -> str:
    """A configuration file as a message names it: relative to the working directory when inside it."""
    absolute = path.resolve()
    try:
        return absolute.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return absolute.as_posix()


def _config(values: Mapping[str, Any], path: Path, source: str | None = None) -> Config:
    """A Config of one table's checked values; ``source`` names it in messages (default: the file)."""
    options = {key: value for key, value in values.items() if key in OPTIONS}
    selection = Selection(
        select=values.get("select"),
        extend_select=values.get("extend-select", ()),
        ignore=(*values.get("ignore", ()), *values.get("extend-ignore", ())),
    )
    return Config(
        path=path.resolve(),
        root=path.resolve().parent,
        selection=selection,
        per_file_ignores=(*values.get("per-file-ignores", ()), *values.get("extend-per-file-ignores", ())),
        severity=values.get("severity", ()),
        fail_on=values.get("fail-on"),
        unsafe_fixes=values.get("unsafe-fixes"),
        exclude=values.get("exclude"),
        extend_exclude=values.get("extend-exclude", ()),
        force_exclude=values.get("force-exclude"),
        respect_gitignore=values.get("respect-gitignore"),
        output_format=values.get("output-format"),
        fixable=values.get("fixable"),
        unfixable=values.get("unfixable", ()),
        options=options,
        option_sources=dict.fromkeys(options, source or source_label(path)),
        baseline=path.resolve().parent / values["baseline"] if "baseline" in values else None,
        html_thumbnails=values.get("html-thumbnails"),
        timeout=values.get("timeout"),
        max_archive_bytes=values.get("max-archive-bytes"),
    )


def check_option(key: str, value: Any, fail: Problem) -> Any:
    """One rule option (SPEC §2), validated and normalized by its declaration; ``fail(problem)`` builds the error."""
    try:
        return OPTIONS[key].parse(value)
    except InvalidOption as error:
        raise fail(str(error)) from None


def _string_list(value: Any, fail: Problem) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(item, str) for item in value):
        raise fail(f"must be a list of strings, not {_describe(value)}")
    return tuple(value)


def _level(value: Any, fail: Problem) -> Severity:
    if value not in LEVELS:
        raise fail(f"must be one of {', '.join(LEVELS)}, not {_describe(value)}")
    return Severity(value)


def _quote_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else '"' + key.replace('"', '\\"') + '"'


def _suggest(word: str, choices: Iterable[str]) -> str:
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


# -- selection --------------------------------------------------------------------


def _catalog() -> tuple[str, ...]:
    from avalint.analysis.registry import rules

    return tuple(rules())


def check_selector(selector: str, catalog: Iterable[str], fail: Problem) -> str:
    """A code, a prefix of codes or ``ALL``, normalized; unknown ones are errors naming it."""
    text = selector.strip().upper()
    if text == "ALL":
        return text
    if not _CODE.match(text):
        raise fail(f"{selector!r} is not a rule code or prefix (like AVA301, AVA3 or ALL)")
    if not any(code.startswith(text) for code in catalog):
        hint = _suggest(text, catalog)
        raise fail(f"unknown rule code or prefix {selector!r}: no rule has a code starting with it{hint}")
    return text


def _specificity(selector: str, code: str) -> int:
    """How closely ``selector`` names ``code``: -1 when it does not match, 0 for ALL."""
    if selector == "ALL":
        return 0
    return len(selector) if code.startswith(selector) else -1


def _best(selectors: Iterable[str], code: str) -> int:
    return max((_specificity(s, code) for s in selectors), default=-1)


def apply_selection(layer: Selection, current: frozenset[str], catalog: Iterable[str]) -> frozenset[str]:
    """The rule set after one layer: ``select`` replaces, ``extend-select`` adds, ``ignore`` removes."""
    base = frozenset() if layer.select is not None else current
    chosen = (*(layer.select or ()), *layer.extend_select)
    result = set()
    for code in catalog:
        picked, dropped = _best(chosen, code), _best(layer.ignore, code)
        if dropped >= 0 and dropped >= picked:
            continue
        if picked >= 0 or code in base:
            result.add(code)
    return frozenset(result)


def select_rules(layers: Iterable[Selection], defaults: frozenset[str], catalog: Iterable[str]) -> frozenset[str]:
    """Apply the layers in order (configuration file, then command line) to the defaults."""
    codes = tuple(catalog)
    selected = defaults
    for layer in layers:
        selected = apply_selection(layer, selected, codes)
    return selected


def resolve_severity(overrides: Iterable[tuple[str, Severity]], catalog: Iterable[str]) -> dict[str, Severity]:
    """code -> level for every code an override names; the most specific override wins."""
    overrides = tuple(overrides)
    resolved: dict[str, Severity] = {}
    for code in catalog:
        best: tuple[int, Severity | None] = (-1, None)
        for selector, level in overrides:
            rank = _specificity(selector, code)
            if rank >= best[0] and rank >= 0:
                best = (rank, level)
        if best[1] is not None:
            resolved[code] = best[1]
    return resolved


# -- globs ------------------------------------------------------------------------


@lru_cache(maxsize=256)
def _glob_regex(pattern: str) -> re.Pattern:
    """A gitignore-like glob: ``*`` and ``?`` stay within one path component, ``**`` crosses them."""
    out, i, n = [], 0, len(pattern)
    while i < n:
        if pattern.startswith("**/", i):
            out.append("(?:.*/)?")
            i += 3
            continue
        if pattern.startswith("**", i):
            out.append(".*")
            i += 2
            continue
        char = pattern[i]
        if char == "*":
            out.append("[^/]*")
        elif char == "?":
            out.append("[^/]")
        elif char == "[":
            end = pattern.find("]", i + 2 if pattern[i + 1 : i + 2] in ("!", "^", "]") else i + 1)
            if end < 0:
                out.append(re.escape(char))
            else:
                body = pattern[i + 1 : end]
                if body[:1] in ("!", "^"):
                    body = "^" + body[1:]
                out.append("[" + body.replace("\\", "\\\\") + "]")
                i = end
        else:
            out.append(re.escape(char))
        i += 1
    return re.compile("".join(out) + r"\Z")


@lru_cache(maxsize=256)
def _glob(pattern: str) -> tuple[bool, re.Pattern | None]:
    """(anchored, regex) of an ``exclude``/``per-file-ignores`` pattern; no regex for an empty one."""
    pattern = pattern.strip()
    anchored = "/" in pattern.rstrip("/")
    pattern = pattern.strip("/") if anchored else pattern.rstrip("/")
    if pattern.startswith("./"):
        pattern = pattern[2:]
    return anchored, _glob_regex(pattern) if pattern else None


def glob_matches(pattern: str, relative_path: str, skip: int = 0) -> bool:
    """True when ``pattern`` names the path or a directory it is in.

    A pattern without ``/`` matches any component by name (``tmp``, ``*.bak.ava``);
    one with ``/`` is anchored at the configuration's directory (``legacy/*.ava``,
    ``**/generated``). ``relative_path`` uses ``/``; its first ``skip`` components
    (a directory named on the command line and those above it) are not tested.
    """
    anchored, regex = _glob(pattern)
    if regex is None:
        return False
    parts = [part for part in relative_path.split("/") if part not in ("", ".")]
    if not anchored:
        return any(regex.match(part) for part in parts[skip:])
    return any(regex.match("/".join(parts[: k + 1])) for k in range(skip, len(parts)))


def components(relative_path: str) -> str:
    """A relative path as ``glob_matches`` reads it: its components joined by ``/``, without ``.``."""
    return "/".join(part for part in relative_path.split("/") if part not in ("", "."))


def entry_excluded(patterns: Iterable[str], directory: str, name: str) -> bool:
    """Whether a pattern names the entry ``name`` of ``directory`` (given by ``components``), testing
    the entry alone: ``glob_matches`` with ``skip`` the depth of ``directory``, whose components
    were tested already, for each pattern."""
    path = f"{directory}/{name}" if directory else name
    for pattern in patterns:
        anchored, regex = _glob(pattern)
        if regex is not None and regex.match(path if anchored else name):
            return True
    return False


def relative_to_root(path: str | os.PathLike, root: Path) -> str:
    """``path`` relative to ``root`` with ``/`` (its absolute path when outside ``root``)."""
    absolute, top = os.path.abspath(path), str(root)
    if absolute.startswith("//") or not top.startswith("/") or top.startswith("//"):
        try:  # POSIX's implementation-defined "//" root, or a relative root: as pathlib says
            return Path(absolute).relative_to(root).as_posix()
        except ValueError:
            return Path(absolute).as_posix()
    # The same on strings, for the usual paths: this runs for every file of a run.
    if absolute == top:
        return "."
    prefix = top if top.endswith("/") else top + "/"
    return absolute[len(prefix):] if absolute.startswith(prefix) else absolute

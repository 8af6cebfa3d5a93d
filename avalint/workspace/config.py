"""Configuration files and rule selection (SPEC §5).

A configuration is ``[tool.avalint]`` in ``pyproject.toml`` or the same keys at
the top of ``avalint.toml`` / ``.avalint.toml``. In one directory ``.avalint.toml``
comes first, then ``avalint.toml``, then ``pyproject.toml`` (which counts only when
it has a ``[tool.avalint]`` table). A file is checked with the closest one at or
above its own directory (``ConfigFinder``; the project's is the one found from the
working directory). ``extend = "path"`` lays a file over another one (``inherit``),
the paths of each relative to its own directory, and the globs a file inherits
still name the paths they named where they were declared (``_rebase``). The keys
and how each is checked are declared in ``avalint.workspace.settings``; a file is
bounded in size and shape before it is parsed (``check_toml_shape``). Everything
here is data in, data out: no printing, and every problem is a ``ConfigError``
that names the key and the file, quoting values capped and escaped.

``resolve_settings`` is the one way from a configuration to the settings of a
file, for a run's plan (``avalint.workspace.planning``: the command line's runs and
the API's on a cluster) and the API's single calls (``avalint.api``) alike: the
file's profiles, then what the caller gives (``Given``), then its per-file ignores.
``with_overrides`` lays ``--config "KEY = VALUE"`` over a file.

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

import errno
import functools
import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from avalint.analysis.options import OPTIONS, Options
from avalint.analysis.options import describe as _describe
from avalint.core.diagnostics import Severity
from avalint.core.errors import ConfigError
from avalint.workspace.settings import (
    ADD,
    KEYS,
    LEVELS,
    NOT_IN_PROFILES,
    REPLACE,
    SETTINGS,
    Fail,
    check_option,
    check_selector,
    key_text,
    quote_key,
    shown,
    suggest,
)

if TYPE_CHECKING:
    from avalint.analysis.engine import Settings

__all__ = ["LEVELS", "KEYS", "NOT_IN_PROFILES", "check_option", "check_selector"]

CONFIG_NAMES = (".avalint.toml", "avalint.toml", "pyproject.toml")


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
    extend_fixable: tuple[str, ...] = ()
    unfixable: tuple[str, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict)
    # option key -> where it was set, as a message names it ("pyproject.toml, profile mobile")
    option_sources: Mapping[str, str] = field(default_factory=dict)
    baseline: Path | None = None  # `baseline = "…"`, relative to the file's directory (SPEC §8)
    html_thumbnails: int | None = None  # files with findings the html report draws (default 200)
    timeout: float | None = None  # seconds a file may take before it is abandoned (check --timeout)
    max_findings: int | None = None  # the most findings a report holds per file (None: all)
    max_archive_bytes: int | None = None  # bytes one archive may decompress (None: archives.MAX_ARCHIVE_BYTES)
    # key -> where it was set, as --show-settings names it ("cfg/pyproject.toml", "command line")
    key_sources: Mapping[str, str] = field(default_factory=dict)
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
        chosen = _best((*(("ALL",) if self.fixable is None else self.fixable), *self.extend_fixable), code)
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
        raise ConfigError(f"unknown profile {shown(name)}{suggest(name, self.profile_names())}; {self._listing()}")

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
            result = _laid_over(result, self.named_profile(name), name)
        return result

    def profiles_for(self, relative_path: str | None) -> tuple[str, ...]:
        """The profiles ``per-file-profiles`` picks for a path relative to ``root`` (None: no path), in table order."""
        if relative_path is None:
            return ()
        return tuple(name for pattern, name in self.per_file_profiles if glob_matches(pattern, relative_path))


BUILTIN_PROFILES = ("strict",)

# The ``Config`` fields of the settings a later layer replaces when it sets them, and of those
# it adds to (``avalint.workspace.settings``: each setting's ``inherit``).
_REPLACED = tuple(dict.fromkeys(s.attribute for s in SETTINGS.values() if s.inherit == REPLACE))
_ADDED = tuple(dict.fromkeys(s.attribute for s in SETTINGS.values() if s.inherit == ADD and s.key not in OPTIONS))


def _laid_over(result: Config, layer: Config, name: str) -> Config:
    """``result`` with the profile ``layer`` laid over it: the later layer wins."""
    return replace(
        result,
        later_selections=(*result.later_selections, layer.selection),
        per_file_ignores=result.per_file_ignores + layer.per_file_ignores,
        exclude=layer.exclude or result.exclude,
        extend_exclude=(*result.extend_exclude, *layer.extend_exclude),
        options={**result.options, **layer.options},
        option_sources={**result.option_sources, **layer.option_sources},
        key_sources={**result.key_sources, **layer.key_sources},
        in_force=(*result.in_force, name),
        **_combined(result, layer),
    )


def _combined(lower: Config, upper: Config) -> dict[str, Any]:
    """The REPLACE fields (upper's when set) and ADD fields (lower's then upper's) of two layers;
    severity is an ADD field (the later wins a tie in ``resolve_severity``)."""
    fields = {name: getattr(lower, name) if getattr(upper, name) is None else getattr(upper, name)
              for name in _REPLACED}
    fields.update({name: (*getattr(lower, name), *getattr(upper, name)) for name in _ADDED})
    return fields


# -- finding and reading files ----------------------------------------------------


# What a configuration file may be before it is parsed (SPEC §5): the standard parser takes
# time and memory quadratic in the parts of a dotted key, and recurses into nested arrays and
# inline tables, so both are bounded first, and the size, which bounds the rest.
MAX_CONFIG_BYTES = 1024 * 1024
MAX_KEY_PARTS = 32
MAX_NESTING = 32
_TOKENS = re.compile(r"""[A-Za-z0-9_-]+|"(?:[^"\\\n]|\\.)*"|'[^'\n]*'|#[^\n]*|[ \t]+|.|\n""")


def check_toml_shape(text: str) -> str | None:
    """Why ``text`` is refused before it is parsed (a dotted key of too many parts, arrays or
    inline tables nested too deep), or None. One pass over it, linear in its length."""
    parts = nesting = 0
    after_dot = False
    for token in _TOKENS.finditer(text):
        first = token.group()[0]
        if first in " \t#":
            continue
        if first == ".":
            after_dot = parts > 0
            continue
        if first.isalnum() or first in "_-\"'":
            parts = parts + 1 if after_dot else 1
            after_dot = False
            if parts > MAX_KEY_PARTS:
                return f"a dotted key has more than {MAX_KEY_PARTS} parts"
            continue
        parts, after_dot = 0, False
        nesting += (first in "[{") - (first in "]}")
        if nesting > MAX_NESTING:
            return f"arrays or tables are nested more than {MAX_NESTING} deep"
    return None


def _load_toml(path: Path) -> dict:
    """The TOML document in ``path``, read through ``avalint.core.reading`` (a FIFO, a device or a
    directory is refused, never read or waited on), its size and shape bounded before it is parsed."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.reading import read_regular

    try:
        text = read_regular(path, limit=MAX_CONFIG_BYTES)[0].decode("utf-8")
    except OSError as error:
        if error.errno == errno.EFBIG:
            refused = f"{path}: not read: a configuration file may hold at most {MAX_CONFIG_BYTES} bytes"
            raise ConfigError(refused) from None
        raise ConfigError(f"{path}: cannot read the configuration: {error.strerror or error}") from error
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML (not UTF-8): {error}") from error
    return parse_toml(text, str(path))


def parse_toml(text: str, where: str) -> dict:
    """A TOML document (a file's, or a ``--config`` override's), bounded by ``check_toml_shape``."""
    # Imported here for start-up time: only a run that reads a configuration needs the parser.
    import tomllib

    refused = check_toml_shape(text)
    if refused is not None:
        raise ConfigError(f"{where}: not read: {refused}")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{where}: not valid TOML: {error}") from error
    except RecursionError:
        raise ConfigError(f"{where}: not read: nested too deep") from None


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

# The keys a configuration table may hold, each with the function that checks and
# normalizes its value: ``parse(key, value, fail, catalog)`` (``avalint.workspace.settings``).
KEY_PARSERS = {key: SETTINGS[key].parse for key in KEYS}
PROFILE_KEYS = ("profile", "profiles", "per-file-profiles")


def parse_table(
    table: Mapping[str, Any], fail: Fail, codes: tuple[str, ...], keys: Iterable[str] = KEYS
) -> dict[str, Any]:
    """key -> checked value for every key of ``table``; an unknown key is an error listing ``keys``."""
    keys = tuple(keys)
    for key in table:
        if key not in keys:
            raise fail(key, f"unknown key{suggest(key, keys)}; the keys are {', '.join(keys)}")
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
    label = source_label(path)
    config = replace(
        config,
        profiles=_profiles(table.get("profiles", {}), fail, codes, path),
        key_sources={**config.key_sources, **{key: label for key in NOT_IN_PROFILES if key in table}},
    )
    if "extend" in table:
        target = _extend_target(table["extend"], path, fail, chain)
        parent = _load(target, codes, (*chain, path.resolve()))
        config = replace(inherit(parent, config, frozenset(table)), extends=(target, *parent.extends))
    return _with_profile_choice(config, table, fail)


def with_overrides(base: Config, overrides: Iterable[str], catalog: Iterable[str] | None = None) -> Config:
    """``base`` with ``--config "KEY = VALUE"`` overrides laid over it (ruff's), as a file that extends it
    would be, its globs anchored where ``base``'s are; each key's source is ``command line``."""
    overrides = tuple(overrides)
    if not overrides:
        return base
    codes = tuple(catalog) if catalog is not None else _catalog()
    table: dict[str, Any] = {}
    for text in overrides:

        def fail(key: str, problem: str, text: str = text) -> ConfigError:
            return ConfigError(f"--config {shown(text)}: {key_text(key)}: {problem}")

        document = parse_toml(text, f"--config {shown(text)}")
        for key in document:
            if key in ("extend", "profiles"):
                raise fail(key, "cannot be given on the command line; put it in a configuration file")
        table.update(document)
    own = {key: value for key, value in table.items() if key not in NOT_IN_PROFILES}
    layer = _config(parse_table(own, fail, codes, (*KEYS, *PROFILE_KEYS)), None, "command line", base.root)
    combined = replace(inherit(base, layer, frozenset(table), False), path=base.path, extends=base.extends)
    combined = _with_profile_choice(combined, table, fail)
    return replace(combined, key_sources={**combined.key_sources, **dict.fromkeys(table, "command line")})


def _failing(path: Path) -> Fail:
    """The ``fail(key, problem)`` of one file: the error names the file and the key (as written in it)."""
    prefix = "tool.avalint." if path.name == "pyproject.toml" else ""

    def fail(key: str, problem: str) -> ConfigError:
        return ConfigError(f"{path}: {prefix}{key_text(key)}: {problem}")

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
    target = (path.resolve().parent / SETTINGS["extend"].parse("extend", value, fail, ())).resolve()
    if target in (*chain, path.resolve()):
        cycle = " -> ".join(source_label(link) for link in (*chain, path.resolve(), target))
        raise fail("extend", f"the files extend each other in a cycle: {cycle}")
    return target


def inherit(parent: Config, child: Config, given: frozenset[str], extended: bool = True) -> Config:
    """``child`` (whose table has the keys ``given``) laid over ``parent``, the file it extends
    (ruff's ``extend``), the parent's globs re-anchored at the child's directory.

    A key the child sets replaces the parent's (``exclude``, ``per-file-ignores``,
    ``per-file-profiles``, ``profile``, ``fail-on`` …); the ``extend-…`` keys,
    ``unfixable``, ``severity``, the options and the profiles add to the parent's;
    the parent's selection is a layer below the child's. Where each key was set is
    kept (``key_sources``): an inherited key names the file that set it (marked
    ``(extended)`` unless ``extended`` is false: the child is the command line's).
    """
    mark = _extended if extended else str
    rebase = functools.partial(_rebase, start=parent.root, end=child.root)
    inherited_ignores = tuple((glob, codes) for pattern, codes in parent.per_file_ignores for glob in rebase(pattern))
    return replace(
        child,
        earlier_selections=(*parent.earlier_selections, parent.selection),
        per_file_ignores=(
            *(() if "per-file-ignores" in given else inherited_ignores),
            *child.per_file_ignores,
        ),
        exclude=child.exclude if "exclude" in given else _rebase_all(parent.exclude, rebase),
        extend_exclude=(*(_rebase_all(parent.extend_exclude, rebase) or ()), *child.extend_exclude),
        options={**parent.options, **child.options},
        option_sources={**parent.option_sources, **child.option_sources},
        key_sources={**{key: mark(label) for key, label in parent.key_sources.items()}, **child.key_sources},
        profiles={**{name: _rebased(profile, child.root) for name, profile in parent.profiles.items()},
                  **child.profiles},
        per_file_profiles=tuple((glob, name) for pattern, name in parent.per_file_profiles for glob in rebase(pattern)),
        profile=parent.profile,
        **_combined(parent, child),
    )


def _extended(label: str) -> str:
    """Where an inherited key was set, as ``--show-settings`` names it: ``cfg/pyproject.toml (extended)``."""
    return label if label.endswith(" (extended)") or label == "command line" else f"{label} (extended)"


def _rebase_all(patterns: tuple[str, ...] | None, rebase: Callable[[str], tuple[str, ...]]) -> tuple[str, ...] | None:
    return None if patterns is None else tuple(glob for pattern in patterns for glob in rebase(pattern))


def _rebased(profile: Config, root: Path) -> Config:
    """A profile of an extended file, its globs re-anchored at ``root`` (the file that extends it)."""
    rebase = functools.partial(_rebase, start=profile.root, end=root)
    return replace(
        profile,
        root=root,
        per_file_ignores=tuple(
            (glob, codes) for pattern, codes in profile.per_file_ignores for glob in rebase(pattern)
        ),
        exclude=_rebase_all(profile.exclude, rebase),
        extend_exclude=_rebase_all(profile.extend_exclude, rebase) or (),
    )


def _rebase(pattern: str, start: Path, end: Path) -> tuple[str, ...]:
    """A glob anchored at ``start`` as the globs anchored at ``end`` that name the same paths.

    A name-only glob matches anywhere and stays as it is. Otherwise the glob goes up
    from ``start`` to the directory ``start`` and ``end`` share (the components between
    them are put in front), then down to ``end``: the leading components the path from
    there to ``end`` takes are matched and dropped (``game/skeleton.ava`` anchored at
    ``cfg`` is ``./skeleton.ava`` at ``cfg/game``). A glob that names no path below
    ``end`` is dropped; one that names a directory holding ``end`` becomes ``**``.
    """
    stripped = pattern.strip()
    if "/" not in stripped.rstrip("/") or start == end:
        return (pattern,)
    common = Path(os.path.commonpath((start, end)))
    parts = [part for part in stripped.strip("/").split("/") if part not in ("", ".")]
    up = [part for part in start.relative_to(common).parts]
    down = list(end.relative_to(common).parts)
    found = _descend([*up, *parts], down)
    return tuple(dict.fromkeys(glob if glob == "**" else "./" + glob for glob in found))


def _descend(parts: list[str], down: list[str]) -> list[str]:
    """The globs (as component lists joined) that ``parts`` leaves once it has walked through ``down``."""
    if not down:
        return ["/".join(parts)] if parts else ["**"]
    if not parts:
        return ["**"]  # the glob named a directory above ``end``: everything below it
    head, rest = parts[0], parts[1:]
    if head == "**":
        return ([*_descend(rest, down)] if rest else ["**"]) + _descend(parts, down[1:])
    if _glob_regex(head).match(down[0]):
        return _descend(rest, down[1:])
    return []


def _profiles(value: Any, fail: Fail, codes: tuple[str, ...], path: Path) -> dict[str, Config]:
    if not isinstance(value, dict) or not all(isinstance(table, dict) for table in value.values()):
        raise fail("profiles", f"must be a table of [profiles.NAME] tables, not {_describe(value)}")
    profiles = {}
    for name, table in value.items():
        key = f"profiles.{quote_key(name)}"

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
        (glob, _profile_name(f"per-file-profiles.{quote_key(glob)}", name, fail, config))
        for glob, name in value.items()
    )


def source_label(path: Path) -> str:
    """A configuration file as a message names it: relative to the working directory when inside it."""
    absolute = path.resolve()
    try:
        return absolute.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return absolute.as_posix()


def _config(
    values: Mapping[str, Any], path: Path | None, source: str | None = None, root: Path | None = None
) -> Config:
    """A Config of one table's checked values (fields named by ``SETTINGS``); ``source`` names it in
    messages (default: the file), ``root`` is where its globs are anchored (default: the file's directory)."""
    label = source or (source_label(path) if path is not None else "command line")
    directory = root or (path.resolve().parent if path is not None else Path.cwd().resolve())
    options = {key: value for key, value in values.items() if key in OPTIONS}
    fields: dict[str, Any] = {}
    for key, value in values.items():
        if key not in OPTIONS:
            name = SETTINGS[key].attribute  # extend-ignore and ignore fill one field, for example
            fields[name] = (*fields[name], *value) if name in fields else value
    selection = Selection(
        select=fields.pop("select", None),
        extend_select=fields.pop("extend_select", ()),
        ignore=fields.pop("ignore", ()),
    )
    if "baseline" in fields:
        fields["baseline"] = directory / fields["baseline"]
    return Config(
        path=None if path is None else path.resolve(),
        root=directory,
        selection=selection,
        options=options,
        option_sources=dict.fromkeys(options, label),
        key_sources=dict.fromkeys(values, label),
        **fields,
    )


# -- selection --------------------------------------------------------------------


def _catalog() -> tuple[str, ...]:
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    return tuple(rules())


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


# -- resolving: the one path from configuration files to a file's settings --------


@dataclass(frozen=True)
class Given:
    """What a caller lays over the configuration files: the command line's flags, or the keywords
    of an API call. ``severity`` (code -> level) and ``options`` (rule option key -> value) win over
    the configuration's; the rest is a layer as the command line's flags are."""

    selection: Selection = Selection()
    severity: Mapping[str, Severity] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)
    fail_on: Severity | None = None
    unsafe_fixes: bool | None = None
    profile: str | None = None
    fixable: tuple[str, ...] | None = None
    extend_fixable: tuple[str, ...] = ()
    unfixable: tuple[str, ...] = ()


@dataclass(frozen=True)
class Resolution:
    """The settings one file is checked with, and what they were resolved from."""

    config: Config  # the configuration with the file's profiles laid over it
    profiles: tuple[str, ...]  # those profiles, lowest first
    selected: frozenset[str]  # before the file's per-file-ignores
    ignored: frozenset[str]  # what per-file-ignores turns off for the file
    severity: dict[str, Severity]
    options: Options
    fail_on: Severity
    unsafe_fixes: bool
    unfixable: frozenset[str]

    @functools.cached_property
    def settings(self) -> Settings:
        """The engine's ``Settings`` for the file (``avalint.analysis.engine``), made once."""
        from avalint.analysis.engine import Settings  # for start-up time: the engine loads numpy

        return Settings(self.selected - self.ignored, dict(self.severity), self.options, self.unfixable)


def profiles_in_force(base: Config, given: Given, relative: str | None) -> tuple[str, ...]:
    """Every profile in force for a file (its path relative to ``base.root``; None: no path), lowest first:
    ``profile =``, those ``per-file-profiles`` picks, then the caller's (SPEC §5 precedence)."""
    picked = base.profiles_for(relative) if base.per_file_profiles else ()
    return tuple(name for name in (base.profile, *picked, given.profile) if name is not None)


def resolve_settings(
    base: Config,
    given: Given,
    defaults: frozenset[str],
    catalog: tuple[str, ...],
    relative: str | None = None,
    memo: dict | None = None,
) -> Resolution:
    """The settings of one file: ``base`` (a configuration file as loaded, with what it extends), its
    profiles laid over, ``given`` over that, minus its per-file ignores. The command line and the
    API both come here. ``memo``: a dict kept across the files of one run (one resolution per set
    of profiles and per-file ignores)."""
    memo = {} if memo is None else memo
    names = profiles_in_force(base, given, relative)
    config = memo.get(names)
    if config is None:
        if given.profile is not None:
            base.named_profile(given.profile)  # unknown: a ConfigError naming the profiles there are
        config = memo[names] = base.layered(names)
    ignored = config.ignored_for(relative, catalog) if relative is not None and config.per_file_ignores else frozenset()
    resolution = memo.get((names, ignored))
    if resolution is None:
        resolution = memo[(names, ignored)] = _resolution(config, names, ignored, given, defaults, catalog)
    return resolution


def _resolution(
    config: Config, names: tuple[str, ...], ignored: frozenset[str], given: Given, defaults: frozenset[str],
    catalog: tuple[str, ...],
) -> Resolution:
    options = config.rule_options()
    if given.options:
        options = replace(
            options,
            **{OPTIONS[key].attribute: value for key, value in given.options.items()},
            sources=tuple(source for source in options.sources if source[0] not in given.options),
        )
    fixing = replace(
        config,
        fixable=config.fixable if given.fixable is None else given.fixable,
        extend_fixable=(*config.extend_fixable, *given.extend_fixable),
        unfixable=(*config.unfixable, *given.unfixable),
    )
    return Resolution(
        config=config,
        profiles=names,
        selected=select_rules((*config.selections, given.selection), defaults, catalog),
        ignored=ignored,
        severity={**resolve_severity(config.severity, catalog), **given.severity},
        options=options,
        fail_on=given.fail_on or config.fail_on or Severity.ERROR,
        unsafe_fixes=given.unsafe_fixes if given.unsafe_fixes is not None else bool(config.unsafe_fixes),
        unfixable=frozenset(code for code in catalog if not fixing.fix_allowed(code)),
    )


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

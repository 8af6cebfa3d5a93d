"""Every setting of avalint, each declared once (SPEC §5).

A ``Setting`` says everything there is to say about one setting: its TOML key,
the function that checks and normalizes a configuration value (``parse``), the
type and default as the reference writes them, its help line, the command-line
flag that sets it (if any), the keyword of ``avalint.check``/``avalint.fix``
that sets it (if any), where it may appear (``RUN``: read from the project's
configuration only, for the whole run; ``FILE``: from the configuration closest
to each file, and in profiles unless ``in_profiles`` is false) and how a file
that ``extend``s another combines with it (``inherit``).

Derived from ``SETTINGS``: the keys a configuration accepts and how each is
checked (``avalint.workspace.config``), the fields of ``Config`` they fill, the
shared command-line options (``avalint.cli.common``), the rows of
``--show-settings`` (``avalint.cli.settings``), the API's keyword arguments
and the configuration reference (``reference_markdown``). The rule options of
SPEC §2 are settings too, derived from ``avalint.analysis.options``.

A new setting is one ``Setting`` in ``_DECLARED`` and, unless it shares one, a
field of ``Config`` named by its ``attribute``; a command reads it from the
resolved run (``avalint.workspace.planning.Run``) and, with a flag that is not shared,
declares that flag with ``avalint.cli.common.setting_option``. The tests in
``tests/cli/test_config_settings.py`` hold the derived places to the declaration.

The validators here raise through ``fail(key, problem)`` so that every error
names the file and the key; a value quoted in a message is capped and escaped
(``avalint.analysis.options.describe``).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from avalint.analysis.options import OPTIONS, InvalidOption, toml_value
from avalint.analysis.options import describe as _describe
from avalint.core.diagnostics import Severity
from avalint.core.errors import ConfigError
from avalint.workspace.archives import MAX_ARCHIVE_BYTES

LEVELS = tuple(level.value for level in Severity)
_CODE = re.compile(r"AVA\d{0,3}\Z")
RUN, FILE = "run", "file"
# What a walk skips when ``exclude`` is not set (``avalint.workspace.discovery``).
DEFAULT_EXCLUDES = (".git", ".venv", "venv", "node_modules", "build", "dist", "__pycache__", ".avalint_cache")
# How a file that extends another combines a key with it: REPLACE, the child's value when it
# sets one; ADD, the parent's values then the child's; SPECIAL, handled by ``config.inherit``.
REPLACE, ADD, SPECIAL = "replace", "add", "special"

Fail = Callable[[str, str], ConfigError]  # fail(key, problem): the error naming the key and the file
Problem = Callable[[str], Exception]  # fail(problem): the error to raise, naming what is wrong where
Parser = Callable[[str, Any, Fail, tuple[str, ...]], Any]


# -- values -----------------------------------------------------------------------


def shown(text: str, limit: int = 60) -> str:
    """A string from a configuration as a message quotes it: escaped (``repr``), at most ``limit`` characters."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f"… ({len(text)} characters)"


def key_text(key: str) -> str:
    """A key (dotted, as a message names it) as it is when short and printable, else escaped and capped."""
    return key if len(key) <= 120 and key.isprintable() else shown(key)


def quote_key(key: str) -> str:
    """A key as TOML would write it (quoted when it is not bare), capped for messages."""
    if re.fullmatch(r"[A-Za-z0-9_-]{1,60}", key):
        return key
    if len(key) <= 60 and key.isprintable():
        return '"' + key.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return shown(key)


def suggest(word: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(word[:100], list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_selector(selector: str, catalog: Iterable[str], fail: Problem) -> str:
    """A code, a prefix of codes or ``ALL``, normalized; unknown ones are errors naming it."""
    text = selector.strip().upper()
    if text == "ALL":
        return text
    if not _CODE.match(text):
        raise fail(f"{shown(selector)} is not a rule code or prefix (like AVA301, AVA3 or ALL)")
    catalog = tuple(catalog)
    if not any(code.startswith(text) for code in catalog):
        hint = suggest(text, catalog)
        raise fail(f"unknown rule code or prefix {shown(selector)}: no rule has a code starting with it{hint}")
    return text


def check_option(key: str, value: Any, fail: Problem) -> Any:
    """One rule option (SPEC §2), validated and normalized by its declaration; ``fail(problem)`` builds the error."""
    try:
        return OPTIONS[key].parse(value)
    except InvalidOption as error:
        raise fail(str(error)) from None


def string_list(value: Any, fail: Problem) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(item, str) for item in value):
        raise fail(f"must be a list of strings, not {_describe(value)}")
    return tuple(value)


def level(value: Any, fail: Problem) -> Severity:
    if value not in LEVELS:
        raise fail(f"must be one of {', '.join(LEVELS)}, not {_describe(value)}")
    return Severity(value)


def _selectors(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> tuple[str, ...]:
    listed = string_list(value, lambda problem: fail(key, problem))
    return tuple(check_selector(item, codes, lambda problem: fail(key, problem)) for item in listed)


def _per_file_ignores(
    key: str, value: Any, fail: Fail, codes: tuple[str, ...]
) -> tuple[tuple[str, tuple[str, ...]], ...]:
    if not isinstance(value, dict):
        raise fail(key, f"must be a table of glob = [codes], not {_describe(value)}")
    return tuple((glob, _selectors(f"{key}.{quote_key(glob)}", items, fail, codes)) for glob, items in value.items())


def _severity(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> tuple[tuple[str, Severity], ...]:
    if not isinstance(value, dict):
        raise fail(key, f"must be a table of code = level, not {_describe(value)}")
    found = []
    for code, given in value.items():

        def problem(text: str, code: str = code) -> ConfigError:
            return fail(f"{key}.{quote_key(code)}", text)

        found.append((check_selector(code, codes, problem), level(given, problem)))
    return tuple(found)


def _level(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> Severity:
    return level(value, lambda problem: fail(key, problem))


def _boolean(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> bool:
    if not isinstance(value, bool):
        raise fail(key, f"must be true or false, not {_describe(value)}")
    return value


def _strings(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> tuple[str, ...]:
    return string_list(value, lambda problem: fail(key, problem))


def _path(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> str:
    if not isinstance(value, str) or not value.strip():
        raise fail(key, f"must be the path of a file, relative to this one, not {_describe(value)}")
    return value


def _name(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> str:
    if not isinstance(value, str):
        raise fail(key, f"must be the name of a profile, not {_describe(value)}")
    return value


def _table(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> dict:
    if not isinstance(value, dict):
        raise fail(key, f"must be a table, not {_describe(value)}")
    return value


def _count(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> int:
    if type(value) is not int or value < 0:
        raise fail(key, f"must be a whole number, 0 or more, not {_describe(value)}")
    return value


def _seconds(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> float:
    if type(value) not in (int, float) or not value > 0 or value == float("inf"):
        raise fail(key, f"must be a number of seconds above 0, not {_describe(value)}")
    return float(value)


def output_formats() -> tuple[str, ...]:
    # Imported when a value is checked: the reporters' table is not needed to start the program.
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting.reporters import FORMATS

    return tuple(FORMATS)


def _output_format(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> str:
    formats = output_formats()
    if value not in formats:
        raise fail(key, f"must be one of {', '.join(formats)}, not {_describe(value)}")
    return value


def _option(key: str, value: Any, fail: Fail, codes: tuple[str, ...]) -> Any:
    return check_option(key, value, lambda problem: fail(key, problem))


# -- the declaration --------------------------------------------------------------


@dataclass(frozen=True)
class Flag:
    """How a command-line flag takes its value.

    ``kind``: ``codes`` (repeatable, comma-separated), ``choice`` (one of ``choices``),
    ``switch`` (``--x/--no-x``), ``on`` (a flag that can only turn the setting on),
    ``count`` (a whole number >= 0), ``seconds`` (a number above 0), ``text``.
    ``shared``: made by ``@shared_options`` (else a command declares it itself).
    """

    name: str
    kind: str
    metavar: str | None = None
    choices: tuple[str, ...] = ()
    shared: bool = True


@dataclass(frozen=True)
class Setting:
    """One setting, everything about it in one place (see the module's docstring)."""

    key: str
    parse: Parser
    type: str
    help: str
    default: Any = None
    scope: str = FILE
    flag: Flag | None = None
    api: str | None = None
    in_profiles: bool = True
    inherit: str = REPLACE
    attribute_name: str | None = None  # the ``Config`` field, when not the key in snake case

    @property
    def attribute(self) -> str:
        """The field of ``Config`` (and of ``CommonOptions`` for a flag) the setting fills."""
        return self.attribute_name or self.key.replace("-", "_")

    @property
    def default_text(self) -> str:
        """The default as the reference writes it: TOML, ``none``, or words (``the default rules``)."""
        if self.default is None:
            return "none"
        if isinstance(self.default, str) and (self.default[:1] in "[{" or " " in self.default):
            return self.default
        return toml_value(self.default)


_DECLARED = (
    Setting("select", _selectors, "list of codes",
            "Rules to check, replacing the set so far: codes or prefixes (AVA301, AVA3, ALL).",
            "the default rules", flag=Flag("--select", "codes", "CODES"), api="select", inherit=SPECIAL),
    Setting("extend-select", _selectors, "list of codes", "Rules to check in addition to the set so far.",
            "[]", flag=Flag("--extend-select", "codes", "CODES"), api="extend_select", inherit=SPECIAL),
    Setting("ignore", _selectors, "list of codes", "Rules not to check.", "[]",
            flag=Flag("--ignore", "codes", "CODES"), api="ignore", inherit=SPECIAL),
    Setting("extend-ignore", _selectors, "list of codes", "Rules not to check, besides `ignore`.", "[]",
            inherit=SPECIAL, attribute_name="ignore"),
    Setting("per-file-ignores", _per_file_ignores, "table of glob = [codes]",
            "Rules not to check for the files a glob names (relative to the file that declares it).", "{}",
            inherit=SPECIAL),
    Setting("extend-per-file-ignores", _per_file_ignores, "table of glob = [codes]",
            "More `per-file-ignores`, added to those of the file this one extends.", "{}",
            inherit=SPECIAL, attribute_name="per_file_ignores"),
    Setting("severity", _severity, "table of code = level",
            "The level (error, warning, info) of a code or prefix; the most specific wins.", "{}",
            api="severity", inherit=ADD),
    Setting("fail-on", _level, "error | warning | info", "The lowest level that makes the exit status 1.",
            "error", flag=Flag("--fail-on", "choice", choices=LEVELS)),
    Setting("unsafe-fixes", _boolean, "boolean", "Apply the fixes that change the model's content too.",
            False, flag=Flag("--unsafe-fixes", "switch")),
    Setting("fixable", _selectors, "list of codes", "The codes whose fixes `fix` applies.", ["ALL"],
            flag=Flag("--fixable", "codes", "CODES")),
    Setting("extend-fixable", _selectors, "list of codes", "Codes whose fixes apply, besides `fixable`.", "[]",
            flag=Flag("--extend-fixable", "codes", "CODES"), inherit=ADD),
    Setting("unfixable", _selectors, "list of codes", "The codes whose fixes `fix` never applies.", "[]",
            flag=Flag("--unfixable", "codes", "CODES"), inherit=ADD),
    Setting("exclude", _strings, "list of globs",
            "Paths a walk skips, replacing the defaults (relative to the file that declares them).",
            list(DEFAULT_EXCLUDES),
            inherit=SPECIAL),
    Setting("extend-exclude", _strings, "list of globs", "Paths a walk skips, besides `exclude`.", "[]",
            inherit=SPECIAL),
    Setting("force-exclude", _boolean, "boolean", "Apply `exclude` to the paths named on the command line too.",
            False, scope=RUN, flag=Flag("--force-exclude", "on")),
    Setting("respect-gitignore", _boolean, "boolean", "Skip what `.gitignore` files ignore.", True, scope=RUN),
    Setting("output-format", _output_format, "format name", "The report's format.", "text", scope=RUN,
            flag=Flag("--output-format", "choice", shared=False)),
    Setting("baseline", _path, "path", "The baseline file (SPEC §8), relative to the configuration.",
            "avalint-baseline.json in the project root", scope=RUN,
            flag=Flag("--baseline", "text", "FILE", shared=False)),
    Setting("html-thumbnails", _count, "whole number", "How many files with findings the html report draws.",
            200, scope=RUN, flag=Flag("--html-thumbnails", "count", "N", shared=False)),
    Setting("timeout", _seconds, "seconds", "Abandon a file that takes longer (status timeout, exit 2).", None,
            scope=RUN, flag=Flag("--timeout", "seconds", "SECONDS", shared=False)),
    Setting("max-archive-bytes", _count, "whole number",
            "The most bytes one archive named on the command line may decompress; past it the archive is AVA100.",
            MAX_ARCHIVE_BYTES, scope=RUN),
    Setting("max-findings", _count, "whole number",
            "The most findings reported per file; the report says how many were left out.", None, scope=RUN,
            flag=Flag("--max-findings", "count", "N")),
    Setting("extend", _path, "path",
            "Another configuration file this one is laid over (relative to this one).", None,
            in_profiles=False, inherit=SPECIAL),
    Setting("profile", _name, "profile name", "The profile laid over the configuration for every file.", None,
            flag=Flag("--profile", "text", "NAME"), in_profiles=False, inherit=SPECIAL),
    Setting("profiles", _table, "table of [profiles.NAME]",
            "Named sets of settings (any key but these four), picked by `profile` or `per-file-profiles`.",
            "{}", in_profiles=False, inherit=SPECIAL),
    Setting("per-file-profiles", _table, "table of glob = name", "The profiles laid over the files a glob names.",
            "{}", in_profiles=False, inherit=SPECIAL),
)

# The rule options of SPEC §2, one setting each, as ``avalint.analysis.options`` declares them.
_OPTION_TYPES = {float: "number", tuple: "[low, high] numbers", int: "whole number", type(None): "whole number"}
_RULE_OPTIONS = tuple(
    Setting(key, _option, _OPTION_TYPES.get(type(option.default), type(option.default).__name__),
            option.doc[:1].upper() + option.doc[1:], option.default, api=option.attribute, inherit=ADD)
    for key, option in OPTIONS.items()
)

SETTINGS: dict[str, Setting] = {setting.key: setting for setting in (*_DECLARED, *_RULE_OPTIONS)}
KEYS = tuple(key for key, setting in SETTINGS.items() if setting.in_profiles)  # those a profile may hold too
NOT_IN_PROFILES = tuple(key for key, setting in SETTINGS.items() if not setting.in_profiles)
RUN_WIDE = tuple(key for key, setting in SETTINGS.items() if setting.scope == RUN)


def flagged(shared: bool | None = None) -> tuple[Setting, ...]:
    """The settings with a command-line flag (``shared``: only those ``@shared_options`` makes, or the others)."""
    return tuple(
        setting for setting in SETTINGS.values()
        if setting.flag is not None and (shared is None or setting.flag.shared == shared)
    )


def reference_markdown(examples: Mapping[str, str] | None = None) -> str:
    """The settings reference (docs/settings.md): one row per setting of ``SETTINGS``, with its type, default,
    scope, command-line flag and what it does; ``examples`` (key -> TOML value) fill the example column,
    the default where a key has none."""
    examples = examples or {}
    lines = [
        "| Key | Type | Default | Scope | Option | What it does | Example |",
        "|---|---|---|---|---|---|---|",
    ]
    for setting in SETTINGS.values():
        default = setting.default_text
        shown = default if " " in default and default[:1] not in "[{\"" else f"`{default}`"
        scope = "run-wide" if setting.scope == RUN else "per file"
        if not setting.in_profiles:
            scope += ", not in profiles"
        flag = "" if setting.flag is None else f"`{setting.flag.name}`"
        example = examples.get(setting.key) or (default if shown.startswith("`") and default != "none" else "")
        cells = [f"`{setting.key}`", setting.type, shown, scope, flag, setting.help,
                 f"`{setting.key} = {example}`" if example else ""]
        lines.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
    return "\n".join(lines) + "\n"

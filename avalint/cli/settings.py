"""``check --show-files`` and ``check --show-settings``: what a run would check, and with what.

``--show-files`` lists the inputs, one a line, as discovery finds them.
``--show-settings`` prints the settings in force for the first of them: where
its configuration is and every file read for it (``extend`` may lead out of the
project), then every declared setting (``avalint.workspace.settings``), each
with where it came from: ``default``, the configuration file that set it (as
messages name it, with its profile; an inherited key names the file it comes
from) or ``command line``. Neither checks anything; exit 0.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import click
from click.core import ParameterSource

from avalint.analysis.options import OPTIONS, toml_value
from avalint.cli.common import EXIT_OK, echo
from avalint.reporting.reporters import printable
from avalint.workspace.config import Config, source_label
from avalint.workspace.settings import RUN, SETTINGS, Setting

if TYPE_CHECKING:
    from avalint.analysis.engine import Settings
    from avalint.workspace.discovery import Source
    from avalint.workspace.planning import Run

DEFAULT, COMMAND_LINE = "default", "command line"


def show(run: Run, paths: tuple[str, ...], cache_dir: str | None, settings: bool, output_format: str | None) -> int:
    """Print the files (``settings`` False) or the first file's settings; the exit status."""
    sources = run.sources(paths, cache_dir)
    if not settings:
        names = [source.display for source in sources]
        echo(json.dumps(names, indent=2) + "\n" if output_format == "json" else "".join(
            printable(name) + "\n" for name in names), nl=False)
        return EXIT_OK
    rows = settings_rows(run, sources[0] if sources else None, cache_dir, output_format)
    if output_format == "json":
        document = {key: {"value": value, "source": source} for key, value, source in rows}
        echo(json.dumps(document, indent=2, ensure_ascii=False))
    else:
        width = max(len(key) for key, _, _ in rows)
        echo("".join(f"{key:<{width}}  {_text(value)}  ({source})\n" for key, value, source in rows), nl=False)
    return EXIT_OK


def _text(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_text(item) for item in value) + "]" if value else "[]"
    return printable(str(value))


Row = tuple[str, object, str]  # key, value, where it came from


@dataclass(frozen=True)
class _View:
    """What the rows are read from: the project's run, the file's own run (its closest configuration)
    and its configuration with its profiles laid over."""

    project: Run
    own: Run
    config: Config
    source: Source | None
    settings: Settings | None
    cache_dir: str | None
    output_format: str | None


def settings_rows(run: Run, source: Source | None, cache_dir: str | None, output_format: str | None) -> list[Row]:
    """(key, value, where it came from) for what decides the findings of ``source``: where its
    configuration is, then every declared setting (``avalint.workspace.settings``), a per-file one
    from the file's closest configuration (SPEC §5), a run-wide one from the project's."""
    own = run.for_source(source) if source is not None else run
    config = own.resolution_for(source).config if source is not None else own.config
    settings = own.settings_for(source) if source is not None else None
    view = _View(run, own, config, source, settings, cache_dir, output_format)
    rows = _where_rows(run, own, source)
    rows.append(("cache-dir", str(run.cache_directory(cache_dir)), COMMAND_LINE if cache_dir else DEFAULT))
    for key, setting in SETTINGS.items():
        value = _VALUES[key](view) if key in _VALUES else _declared_value(view, setting)
        rows.append((key, value, _source(view, setting)))
    return rows


def _declared_value(view: _View, setting: Setting) -> object:
    """A setting as its ``Config`` field (or rule option) holds it, else its default."""
    if setting.key in OPTIONS:
        options = view.settings.options if view.settings is not None else view.own.options
        value = getattr(options, OPTIONS[setting.key].attribute)
        return None if value is None else toml_value(value)
    config = view.project.config if setting.scope == RUN else view.config
    value = getattr(config, setting.attribute, None)
    if setting.flag is not None and not setting.flag.shared:
        given = _command_flag(setting)
    else:
        given = getattr(view.own.common, setting.attribute, None) if setting.flag is not None else None
    value = given if given not in (None, (), False) else value
    return setting.default if value is None else value


def _source(view: _View, setting: Setting) -> str:
    """``command line``, the file (or profile) that set the setting, or ``default``."""
    if setting.key == "profile":
        in_force = _profiles(view)
        return _profile_origin(in_force, view.own.common.profile, view.config.key_sources.get("profile", DEFAULT))
    if _on_command_line(view, setting):
        return COMMAND_LINE
    if setting.key in OPTIONS:
        options = view.settings.options if view.settings is not None else view.own.options
        return options.source(setting.key) or DEFAULT
    config = view.project.config if setting.scope == RUN else view.config
    keys = _SOURCE_KEYS.get(setting.key, (setting.key,))
    found = [config.key_sources[key] for key in keys if key in config.key_sources]
    return found[-1] if found else DEFAULT


def _on_command_line(view: _View, setting: Setting) -> bool:
    common = view.own.common
    if setting.key == "output-format":
        return view.output_format is not None
    if setting.key == "select":
        return common.select is not None or bool(common.extend_select or common.ignore)
    if setting.flag is None:
        return False
    if not setting.flag.shared:
        return _command_flag(setting) is not None
    return getattr(common, setting.attribute) not in (None, (), False)


def _command_flag(setting: Setting) -> object | None:
    """The value the running command's own option for ``setting`` was given on the command line
    or through its environment variable (None: not given, or no such option)."""
    context = click.get_current_context(silent=True)
    if context is None or setting.flag is None:
        return None
    for parameter in context.command.params:
        if setting.flag.name in parameter.opts and parameter.name is not None:
            given = context.get_parameter_source(parameter.name)
            if given in (ParameterSource.COMMANDLINE, ParameterSource.ENVIRONMENT):
                return context.params.get(parameter.name)
    return None


# Where a setting whose value several keys decide was set: the last of them found.
_SOURCE_KEYS = {
    "select": ("select", "extend-select", "ignore", "extend-ignore"),
    "exclude": ("exclude", "extend-exclude"),
    "per-file-ignores": ("per-file-ignores", "extend-per-file-ignores"),
    "extend-per-file-ignores": ("per-file-ignores", "extend-per-file-ignores"),
    "ignore": ("ignore", "extend-ignore"),
    "extend-ignore": ("ignore", "extend-ignore"),
    "unfixable": ("fixable", "extend-fixable", "unfixable"),
}


def _flattened(view: _View, name: str) -> list[str]:
    layers = (*view.config.selections, view.own.command_line)
    return [code for layer in layers for code in getattr(layer, name)]


def _baseline(view: _View) -> str:
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting.baseline import locate

    given = _command_flag(SETTINGS["baseline"])
    return str(locate(None if given is None else str(given), view.project.config.baseline,
                      view.project.project_root)[0])


_VALUES: dict[str, Callable[[_View], object]] = {
    "select": lambda view: sorted(view.settings.selected if view.settings is not None else view.own.selected),
    "extend-select": lambda view: _flattened(view, "extend_select"),
    "ignore": lambda view: _flattened(view, "ignore"),
    "extend-ignore": lambda view: _flattened(view, "ignore"),
    "per-file-ignores": lambda view: sorted(set(view.own.selected) - set(view.settings.selected))
    if view.settings is not None else [],
    "extend-per-file-ignores": lambda view: [f"{glob} = {list(codes)}" for glob, codes in view.config.per_file_ignores],
    "severity": lambda view: {code: level.value for code, level in sorted(view.own.severity.items())} or None,
    "fail-on": lambda view: view.own.fail_on.value,
    "unsafe-fixes": lambda view: view.own.unsafe_fixes,
    "fixable": lambda view: list(view.own.given.fixable or view.config.fixable or ("ALL",)),
    "extend-fixable": lambda view: [*view.config.extend_fixable, *view.own.given.extend_fixable],
    "unfixable": lambda view: sorted(view.own.unfixable),
    "exclude": lambda view: list(view.own.excludes(view.cache_dir)),
    "force-exclude": lambda view: view.own.common.force_exclude or bool(view.project.config.force_exclude),
    "respect-gitignore": lambda view: view.project.config.respect_gitignore is not False,
    "output-format": lambda view: view.output_format or view.project.config.output_format or "text",
    "baseline": _baseline,
    "max-findings": lambda view: view.project.max_findings,
    "extend": lambda view: [source_label(path) for path in view.own.base.extends] or None,
    "profile": lambda view: list(_profiles(view)) or None,
    "profiles": lambda view: list(view.own.base.profile_names()),
    "per-file-profiles": lambda view: [f"{glob} = {name}" for glob, name in view.own.base.per_file_profiles],
}


def _profiles(view: _View) -> tuple[str, ...]:
    return view.own.profiles_for(view.source) if view.source is not None else view.own.config.in_force


def _where_rows(project: Run, own: Run, source: Source | None) -> list[Row]:
    """The file, its configuration, every configuration file read for it, and the project root."""
    config, common = own.config, own.common
    found = "closest to the file" if own is not project else "found"
    if common.isolated:
        where = "--isolated"
    elif common.config:
        where = COMMAND_LINE
    else:
        where = found if config.path is not None else "none found at or above the working directory"
    read = [str(path) for path in (config.path, *own.base.extends) if path is not None]
    return [
        ("file", None if source is None else source.display, COMMAND_LINE if source is not None else "no file found"),
        ("configuration", None if config.path is None else str(config.path), where),
        ("configuration-files", read, "read for this file" if read else DEFAULT),
        ("project-root", str(project.project_root), _label(project) if project.config.path else "working directory"),
    ]


def _profile_origin(in_force: tuple[str, ...], given: str | None, here: str) -> str:
    """Where the profiles in force come from: the file, the command line (``--profile``), or both."""
    from_file = len(in_force) > (given is not None)
    origins = [here] * from_file + [COMMAND_LINE] * (given is not None)
    return ", ".join(origins) or DEFAULT


def _label(run: Run) -> str:
    return DEFAULT if run.config.path is None else source_label(run.config.path)

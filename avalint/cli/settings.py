"""``check --show-files`` and ``check --show-settings``: what a run would check, and with what.

``--show-files`` lists the inputs, one a line, as discovery finds them.
``--show-settings`` prints the settings in force for the first of them, each
with where it came from: ``default``, the configuration file (as messages name
it, with its profile) or ``command line``. Neither checks anything; exit 0.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from avalint.analysis.options import OPTIONS, toml_value
from avalint.cli.common import EXIT_OK, echo
from avalint.reporting.reporters import printable
from avalint.workspace.config import Config, source_label

if TYPE_CHECKING:
    from avalint.analysis.engine import Settings
    from avalint.cli.common import Run
    from avalint.workspace.discovery import Source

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


def settings_rows(run: Run, source: Source | None, cache_dir: str | None, output_format: str | None) -> list[Row]:
    """(key, value, where it came from) for everything that decides the findings of ``source``:
    its own configuration's keys (the closest file, SPEC §5), then those of the whole run."""
    own = run.for_source(source) if source is not None else run
    settings = own.settings_for(source) if source is not None else None
    return [
        *_where_rows(run, own, source),
        *_rule_rows(own, settings),
        *_run_wide_rows(run, output_format, cache_dir),
        ("exclude", list(own.excludes(cache_dir)), _origin(own, False, _excludes_given(own.config))),
        *_option_rows(own, settings),
    ]


def _origin(run: Run, given_on_command_line: bool, in_file: bool) -> str:
    return COMMAND_LINE if given_on_command_line else (_label(run) if in_file else DEFAULT)


def _where_rows(project: Run, own: Run, source: Source | None) -> list[Row]:
    """The file, its configuration and profiles, and the project root."""
    config, common = own.config, own.common
    in_force = own.profiles_for(source) if source is not None else config.in_force
    found = "closest to the file" if own is not project else "found"
    return [
        ("file", None if source is None else source.display, COMMAND_LINE),
        ("configuration", None if config.path is None else str(config.path),
         "--isolated" if common.isolated else (COMMAND_LINE if common.config else found)),
        ("profile", list(in_force) or None, _profile_origin(in_force, common.profile, _label(own))),
        ("project-root", str(project.project_root), _label(project) if project.config.path else "working directory"),
    ]


def _rule_rows(run: Run, settings: Settings | None) -> list[Row]:
    """Which rules run, at which level, what fails and what ``fix`` may do."""
    config, common, here = run.config, run.common, _label(run)
    selected = sorted(settings.selected if settings is not None else run.selected)
    command_selection = common.select is not None or bool(common.extend_select or common.ignore)
    ignored = sorted(set(run.selected) - set(selected))
    return [
        ("select", selected, _origin(run, command_selection, _selection_given(config))),
        ("per-file-ignores", ignored, here if ignored else DEFAULT),
        ("severity", {code: level.value for code, level in sorted(run.severity.items())} or None,
         here if config.severity else DEFAULT),
        ("fail-on", run.fail_on.value, _origin(run, common.fail_on is not None, config.fail_on is not None)),
        ("unsafe-fixes", run.unsafe_fixes,
         _origin(run, common.unsafe_fixes is not None, config.unsafe_fixes is not None)),
        ("unfixable", sorted(run.unfixable), here if run.unfixable else DEFAULT),
    ]


def _run_wide_rows(project: Run, output_format: str | None, cache_dir: str | None) -> list[Row]:
    """The keys of the whole run, from the project's configuration (SPEC §5), not the file's."""
    from avalint.reporting.baseline import locate

    config, common = project.config, project.common
    baseline, named = locate(None, config.baseline, project.project_root)
    return [
        ("output-format", output_format or config.output_format or "text",
         _origin(project, output_format is not None, config.output_format is not None)),
        ("force-exclude", common.force_exclude or bool(config.force_exclude),
         _origin(project, common.force_exclude, config.force_exclude is not None)),
        ("respect-gitignore", config.respect_gitignore is not False,
         _origin(project, False, config.respect_gitignore is not None)),
        ("cache-dir", str(project.cache_directory(cache_dir)), COMMAND_LINE if cache_dir else DEFAULT),
        ("baseline", str(baseline), _label(project) if named else DEFAULT),
    ]


def _option_rows(run: Run, settings: Settings | None) -> list[Row]:
    """Each rule option (SPEC §2), with the file or profile that set it."""
    options = settings.options if settings is not None else run.options
    rows: list[Row] = []
    for key, declared in OPTIONS.items():
        value = getattr(options, declared.attribute)
        rows.append((key, None if value is None else toml_value(value), options.source(key) or DEFAULT))
    return rows


def _excludes_given(config: Config) -> bool:
    return config.exclude is not None or bool(config.extend_exclude)


def _profile_origin(in_force: tuple[str, ...], given: str | None, here: str) -> str:
    """Where the profiles in force come from: the file, the command line (``--profile``), or both."""
    from_file = len(in_force) > (given is not None)
    origins = [here] * from_file + [COMMAND_LINE] * (given is not None)
    return ", ".join(origins) or DEFAULT


def _selection_given(config: Config) -> bool:
    selection = config.selection
    return selection.select is not None or bool(selection.extend_select or selection.ignore)


def _label(run: Run) -> str:
    return DEFAULT if run.config.path is None else source_label(run.config.path)

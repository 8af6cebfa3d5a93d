"""``check --show-files`` and ``check --show-settings``: what a run would check, and with what.

``--show-files`` lists the inputs, one a line, as discovery finds them.
``--show-settings`` prints the settings in force for the first of them, each
with where it came from: ``default``, the configuration file (as messages name
it, with its profile) or ``command line``. Neither checks anything; exit 0.
"""

from __future__ import annotations

import json

from avalint.commands.common import EXIT_OK, echo
from avalint.config import source_label
from avalint.options import OPTIONS, toml_value
from avalint.reporters import printable

DEFAULT, COMMAND_LINE = "default", "command line"


def show(run, paths, cache_dir: str | None, settings: bool, output_format: str | None) -> int:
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


def settings_rows(run, source, cache_dir: str | None, output_format: str | None) -> list[tuple[str, object, str]]:
    """(key, value, where it came from) for everything that decides the findings of ``source``."""
    from avalint.baseline import locate

    config, common = run.config, run.common
    here = _label(run)

    def origin(given_on_command_line: bool, in_file: bool) -> str:
        return COMMAND_LINE if given_on_command_line else (here if in_file else DEFAULT)

    in_force = run.profiles_for(source) if source is not None else config.in_force
    rows: list[tuple[str, object, str]] = [
        ("file", None if source is None else source.display, COMMAND_LINE),
        ("configuration", None if config.path is None else str(config.path),
         "--isolated" if common.isolated else (COMMAND_LINE if common.config else "found")),
        ("profile", list(in_force) or None, _profile_origin(in_force, common.profile, here)),
        ("project-root", str(run.project_root), here if config.path else "working directory"),
    ]
    settings = run.settings_for(source) if source is not None else None
    selected = sorted(settings.selected if settings is not None else run.selected)
    command_selection = common.select is not None or bool(common.extend_select or common.ignore)
    rows.append(("select", selected, origin(command_selection, _selection_given(config))))
    ignored = sorted(set(run.selected) - set(selected))
    rows.append(("per-file-ignores", ignored, here if ignored else DEFAULT))
    rows.append(("severity", {code: level.value for code, level in sorted(run.severity.items())} or None,
                 here if config.severity else DEFAULT))
    rows.append(("fail-on", run.fail_on.value, origin(common.fail_on is not None, config.fail_on is not None)))
    rows.append(("unsafe-fixes", run.unsafe_fixes,
                 origin(common.unsafe_fixes is not None, config.unsafe_fixes is not None)))
    rows.append(("unfixable", sorted(run.unfixable), here if run.unfixable else DEFAULT))
    rows.append(("output-format", output_format or config.output_format or "text",
                 origin(output_format is not None, config.output_format is not None)))
    excludes_given = config.exclude is not None or bool(config.extend_exclude)
    rows.append(("exclude", list(run.excludes(cache_dir)), here if excludes_given else DEFAULT))
    rows.append(("force-exclude", common.force_exclude or bool(config.force_exclude),
                 origin(common.force_exclude, config.force_exclude is not None)))
    rows.append(("respect-gitignore", config.respect_gitignore is not False,
                 here if config.respect_gitignore is not None else DEFAULT))
    rows.append(("cache-dir", str(run.cache_directory(cache_dir)), COMMAND_LINE if cache_dir else DEFAULT))
    baseline, named = locate(None, config.baseline, run.project_root)
    rows.append(("baseline", str(baseline), here if named else DEFAULT))
    options = settings.options if settings is not None else run.options
    for key, declared in OPTIONS.items():
        value = getattr(options, declared.attribute)
        rows.append((key, None if value is None else toml_value(value), options.source(key) or DEFAULT))
    return rows


def _profile_origin(in_force: tuple[str, ...], given: str | None, here: str) -> str:
    """Where the profiles in force come from: the file, the command line (``--profile``), or both."""
    from_file = len(in_force) > (given is not None)
    origins = [here] * from_file + [COMMAND_LINE] * (given is not None)
    return ", ".join(origins) or DEFAULT


def _selection_given(config) -> bool:
    selection = config.selection
    return selection.select is not None or bool(selection.extend_select or selection.ignore)


def _label(run) -> str:
    return DEFAULT if run.config.path is None else source_label(run.config.path)

"""What the public functions of ``avalint`` share: one input rule, one set of options.

Input rule: bytes-like (``bytes``, ``bytearray``, ``memoryview``) is a file's
contents; ``str`` or ``os.PathLike`` is a path; an object with ``read()`` is a
binary file, read from where it stands and left open. Anything else (an ``int``
file descriptor included) is an ``ArgumentError``, a ``TypeError`` naming the
parameter. A path that cannot be read is a ``ReadError`` wherever it is given.

Options: ``select``, ``ignore``, ``extend_select`` (codes or prefixes, as on
the command line), ``severity`` (code or prefix -> level), the rule options of
SPEC §2 under their Python names, and ``config``: None reads no configuration
file, ``True`` finds one as the command line does (the closest at or above the
file's directory), a path names one. What is given in the call is laid over
the configuration file.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import UnionType
from typing import Any, Protocol, TypedDict, TypeGuard, Union, Unpack, get_args, get_origin, get_type_hints

from avalint.core.errors import ArgumentError, ConfigError, ReadError


class Readable(Protocol):
    """A binary file object: ``read()`` returns bytes."""

    def read(self) -> bytes: ...


class Writable(Protocol):
    """A binary file object: ``write(bytes)``."""

    def write(self, data: bytes, /) -> int: ...


BytesLike = bytes | bytearray | memoryview
Source = BytesLike | str | os.PathLike[str] | Readable
Selectors = str | Iterable[str] | None


class RuleOptions(TypedDict, total=False):
    """The rule options of SPEC §2 as keyword arguments (``edge_tolerance=1e-4``), for type checkers.

    The options are declared once, in ``avalint.analysis.options.Options``; a test keeps
    these keys and types equal to that declaration.
    """

    edge_tolerance: float
    coincident_tolerance: float
    color_range: tuple[float, float]
    max_texture_pixels: int
    max_archive_member: int
    max_vertices: int | None
    max_patches: int | None
    max_texture_side: int | None
    max_total_texture_pixels: int | None
    max_bones: int | None
    max_bone_depth: int | None
    max_file_size: int | None


def _describe(value: object) -> str:
    return f"{type(value).__name__} {value!r}" if isinstance(value, (int, float, str)) else type(value).__name__


def is_bytes_like(value: object) -> TypeGuard[bytes | bytearray | memoryview]:
    return isinstance(value, (bytes, bytearray, memoryview))


def is_path(value: object) -> TypeGuard[str | os.PathLike]:
    return isinstance(value, (str, os.PathLike))


def read_source(source: object, parameter: str = "source") -> tuple[bytes, str | None]:
    """The bytes of a source, and its path when it is one."""
    if is_bytes_like(source):
        return bytes(source), None
    if isinstance(source, (bool, int)):
        raise ArgumentError(
            f"{parameter}: an int is not a source (a file descriptor would be read and closed); "
            "pass a path, the file's bytes, or a binary file object"
        )
    if is_path(source):
        path = os.fspath(source)
        # Imported here for start-up time: only this path needs it.
        from avalint.core.reading import read_regular

        try:
            return read_regular(path)[0], os.fsdecode(path)  # never a FIFO or a device
        except OSError as error:
            raise ReadError(error.errno, error.strerror or str(error), path) from error
    read = getattr(source, "read", None)
    if callable(read):
        data = read()
        if isinstance(data, str):
            raise ArgumentError(f"{parameter}: the file object is open in text mode; open it in binary mode ('rb')")
        if not is_bytes_like(data):
            raise ArgumentError(f"{parameter}: read() returned {type(data).__name__}, not bytes")
        return bytes(data), None
    raise ArgumentError(
        f"{parameter}: expected bytes, a path (str or os.PathLike) or a binary file object, not {_describe(source)}"
    )


def display_name(source: object, path: str | None, name: object) -> str:
    """The file name diagnostics carry: ``name``, else the path, else a file object's name, else ``-``."""
    if name is not None:
        if not isinstance(name, str):
            raise ArgumentError(f"name: expected a str, not {_describe(name)}")
        return name
    if path is not None:
        return path
    attribute = getattr(source, "name", None)
    return attribute if isinstance(attribute, str) else "-"


def check_bool(parameter: str, value: object, *, optional: bool = False) -> None:
    if isinstance(value, bool) or (optional and value is None):
        return
    raise ArgumentError(f"{parameter}: expected True or False, not {_describe(value)}")


def check_int(parameter: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ArgumentError(f"{parameter}: expected an int, not {_describe(value)}")
    return value


# -- settings ---------------------------------------------------------------------


@dataclass(frozen=True)
class Resolved:
    """What one call works with: the engine settings and the configuration's ``unsafe-fixes``."""

    settings: Any  # avalint.analysis.engine.Settings
    unsafe_fixes: bool


def _selectors(parameter: str, value: object, codes: tuple[str, ...]) -> tuple[str, ...]:
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.config import check_selector

    if isinstance(value, str):
        value = [value]
    if not isinstance(value, Iterable) or is_bytes_like(value):
        raise ArgumentError(f"{parameter}: expected a code or a list of codes, not {_describe(value)}")
    items = list(value)
    for item in items:
        if not isinstance(item, str):
            raise ArgumentError(f"{parameter}: expected codes as str, not {_describe(item)}")

    def fail(problem: str) -> ConfigError:
        return ConfigError(f"{parameter}: {problem}")

    return tuple(check_selector(item, codes, fail) for item in items)


def _severity(value: object, codes: tuple[str, ...]) -> dict[str, Any]:
    # Imported here for start-up time: only this path needs it.
    from avalint.core.diagnostics import Severity
    from avalint.workspace.config import LEVELS, check_selector, resolve_severity

    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ArgumentError(f"severity: expected a mapping of code to level, not {_describe(value)}")
    overrides = []
    for code, level in value.items():
        if not isinstance(code, str) or not isinstance(level, str):
            raise ArgumentError(f"severity: expected str codes and levels, not {_describe(code)}: {_describe(level)}")
        selector = check_selector(code, codes, lambda problem: ConfigError(f"severity: {problem}"))
        if level not in LEVELS:
            raise ConfigError(f"severity[{code!r}]: must be one of {', '.join(LEVELS)}, not {level!r}")
        overrides.append((selector, Severity(level)))
    return resolve_severity(overrides, codes)


def _accepts(hint: Any, value: object) -> bool:
    """Whether ``value`` has the type an option is declared with (its value is checked by the option)."""
    if get_origin(hint) is Union or isinstance(hint, UnionType):
        return any(_accepts(arg, value) for arg in get_args(hint))
    if hint is type(None):
        return value is None
    if isinstance(value, bool):
        return hint is bool
    if hint is float:
        return isinstance(value, (int, float))
    origin = get_origin(hint) or hint
    if origin is tuple:
        return isinstance(value, (tuple, list))
    return isinstance(origin, type) and isinstance(value, origin)


def option_values(options: Mapping[str, object]) -> dict[str, Any]:
    """Rule options given as keywords, checked by their declaration (``avalint.analysis.options``), by config key."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.options import OPTIONS, Options
    from avalint.workspace.config import check_option

    by_attribute = {option.attribute: option for option in OPTIONS.values()}
    hints = get_type_hints(Options)
    values: dict[str, Any] = {}
    for name, value in options.items():
        option = by_attribute.get(name)
        if option is None:
            raise ArgumentError(f"unexpected keyword argument {name!r}; the rule options are {', '.join(by_attribute)}")
        if not _accepts(hints[name], value):
            raise ArgumentError(f"{name}: expected {_hint_name(hints[name])}, not {_describe(value)}")
        if value is None:  # the declared type allows it: the option's "no limit"
            values[option.key] = None
            continue
        given = list(value) if isinstance(value, tuple) else value
        refuse = lambda problem, name=name: ConfigError(f"{name}: {problem}")  # noqa: E731
        values[option.key] = check_option(option.key, given, refuse)
    return values


def _hint_name(hint: Any) -> str:
    return getattr(hint, "__name__", None) or str(hint)


def _not_a_config(config: object) -> ArgumentError:
    return ArgumentError(f"config: expected None, True or a path, not {_describe(config)}")


def _config(config: object, path: str | None, codes: tuple[str, ...]):
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.config import Config, discover_config, load_config

    if config is None or config is False:
        return Config()
    if config is True:
        start = Path(path).resolve().parent if path is not None else None
        return discover_config(codes, start)
    if is_path(config):
        return load_config(config, codes)
    raise _not_a_config(config)


def _invocation(config: object):
    """The run a call's ``config`` asks for, as the command line would be asked for it (an
    ``avalint.workspace.planning.CommonOptions``): None (or False) is ``--isolated``; True, the
    configuration found from the working directory and, for each file, the one closest to it; a
    path, ``--config PATH``."""
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.planning import CommonOptions

    if config is None or config is False:
        return CommonOptions(isolated=True)
    if config is True:
        return CommonOptions()
    if is_path(config):
        return CommonOptions(config=os.fspath(config))
    raise _not_a_config(config)


def _given(*, select: object, ignore: object, extend_select: object, severity: object,
           options: Mapping[str, object], codes: tuple[str, ...]):
    """What a call lays over the configuration (an ``avalint.workspace.config.Given``), its selectors,
    severities and rule options checked."""
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.config import Given, Selection

    return Given(
        selection=Selection(
            select=None if select is None else _selectors("select", select, codes),
            extend_select=() if extend_select is None else _selectors("extend_select", extend_select, codes),
            ignore=() if ignore is None else _selectors("ignore", ignore, codes),
        ),
        severity=_severity(severity, codes),
        options=option_values(options),
    )


def resolve(
    *,
    path: str | None,
    name: str,
    select: object,
    ignore: object,
    extend_select: object,
    severity: object,
    config: object,
    options: Mapping[str, object],
) -> Resolved:
    """The settings of one call: the configuration (when asked) with the call's options laid over it,
    resolved as the command line resolves them (``avalint.workspace.config.resolve_settings``:
    the configuration's profiles, the files it extends, its per-file ignores)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules
    from avalint.workspace.config import relative_to_root, resolve_settings
    from avalint.workspace.planning import default_rules

    codes = tuple(rules())
    given = _given(select=select, ignore=ignore, extend_select=extend_select, severity=severity, options=options,
                   codes=codes)
    found = _config(config, path, codes)
    defaults = default_rules()
    relative = relative_to_root(path or name, found.root) if path is not None or name != "-" else None
    resolution = resolve_settings(found, given, defaults, codes, relative)
    return Resolved(resolution.settings, resolution.unsafe_fixes)


def read_resolved(source: object, name: object, read: bool = True, **call: Any) -> tuple[bytes, str, Resolved]:
    """What ``check`` and ``fix`` start from: the source's bytes (none unless ``read``: a ``Model`` is
    not read), the name its diagnostics carry, and its settings (``call``: ``resolve``'s keywords but
    the path and the name)."""
    data, path = read_source(source) if read else (b"", None)
    file = display_name(source, path, name)
    return data, file, resolve(path=path, name=file, **call)


def exported(source: object, *, name: object, tessellation: object, container: object):
    """What ``export`` works with: the source (or a ``Model``) decoded and exported, an
    ``avalint.repair.export.Export`` (its bytes, the patches left out, its notes)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.format.decode import loads
    from avalint.format.model import Model
    from avalint.repair.export import export_model

    if isinstance(source, Model):
        model, path = source, None
    else:
        data, path = read_source(source)
        model = loads(data)
    file = display_name(source, path, name)
    return export_model(model, name=file, tessellation=tessellation, container=container)  # type: ignore[arg-type]

# -- runs ---------------------------------------------------------------------------


def check_on_cluster(
    paths: Iterable[str | os.PathLike[str]],
    client: Any,  # a distributed.Client
    *,
    select: Selectors = None,
    ignore: Selectors = (),
    extend_select: Selectors = (),
    severity: Mapping[str, str] | None = None,
    config: bool | str | os.PathLike[str] | None = None,
    timeout: float | None = None,
    max_memory: int | None = None,
    **options: Unpack[RuleOptions],
) -> list[Any]:  # avalint.workspace.distributed.FileResult
    """Check files and directories (``*.ava`` under them, archives, fsspec URLs) on the Dask cluster
    of ``client``: one ``FileResult`` per file, in the order a local run reports them.

    The files are those ``avalint check PATHS`` finds, each checked with the settings it gets
    there (``avalint.workspace.planning``): ``config=True`` is a plain ``avalint check`` in the
    working directory (its configuration's ``exclude``, ``extend-exclude``, ``force-exclude``,
    ``respect-gitignore``, ``max-archive-bytes``, and each nested configuration's, for the files
    below it), a path is ``--config PATH``, None is ``--isolated`` (the default excludes and
    ``.gitignore`` still apply). The workers read the files: name paths on a file system they
    share, or URLs. Options as for ``avalint.check``; ``timeout`` (seconds per file, else the
    configuration's ``timeout``) and ``max_memory`` (MB per worker child) as ``--timeout`` and
    ``--max-memory``. An unreadable file is its AVA100 diagnostic, not an exception.
    """
    # Here, not at the top: ``import avalint.api`` (every public function) stays light.
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules
    from avalint.workspace.distributed import FileResult, batches_of, check_batches
    from avalint.workspace.isolation import Limits
    from avalint.workspace.pipeline import planned
    from avalint.workspace.planning import plan

    given = _given(select=select, ignore=ignore, extend_select=extend_select, severity=severity, options=options,
                   codes=tuple(rules()))
    run = plan(_invocation(config), given)
    sources = list(run.iter_sources([os.fspath(path) for path in paths]))
    tasks = [(source, settings, False, None) for source, settings in planned(run, sources)]
    reports: list[Any] = [None] * len(tasks)
    limits = Limits(timeout if timeout is not None else run.config.timeout, max_memory)
    check_batches(client, batches_of(tasks, client), limits, reports.__setitem__)
    return [FileResult(r.file, r.diagnostics, r.status, r.status_detail) for r in reports]

"""What ``avalint render`` and ``avalint textures`` share: one input, decoded and checked, and PNG output.

The findings come from the configuration in effect for the file, as ``check``
would report them (the closest configuration, ``--config``, ``--isolated``, ``--profile``). Exit status: 0 when the
pictures were written, whatever the findings; 2 when they could not be.
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import click

from avalint.cli.common import CommonOptions, Failure, _split, resolve

if TYPE_CHECKING:
    from avalint.format.model import Model

_SELECTION = (
    ("--select", "Rules whose findings are marked, replacing the configured set (codes or prefixes)."),
    ("--extend-select", "Rules to mark in addition to the configured set."),
    ("--ignore", "Rules not to mark."),
)
_CONFIGURATION = (
    click.option("--config", "config", metavar="PATH", type=click.Path(dir_okay=False),
                 help="Use this configuration file instead of looking for the one closest to the file."),
    click.option("--isolated", is_flag=True, help="Ignore every configuration file."),
    click.option("--profile", "profile", metavar="NAME",
                 help="Lay this configuration profile over the others (strict is built in)."),
    click.option("-v", "--verbose", is_flag=True, help="Tracebacks on internal errors."),
)
_SELECTION_OPTIONS = tuple(
    click.option(flag, flag[2:].replace("-", "_"), multiple=True, metavar="CODES", help=text)
    for flag, text in _SELECTION
)


def configuration_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """``--config``, ``--isolated``, ``--profile`` and ``--verbose``, handed to the command as one ``common``."""

    @functools.wraps(command)
    def wrapper(*args: Any, config: str | None, isolated: bool, profile: str | None, verbose: bool,
                **kwargs: Any) -> Any:
        select, extend_select, ignore = (kwargs.pop(name, ()) for name in ("select", "extend_select", "ignore"))
        common = CommonOptions(
            select=_split(select) if select else None, extend_select=_split(extend_select), ignore=_split(ignore),
            config=config, isolated=isolated, profile=profile, verbose=verbose,
        )
        return command(*args, common=common, **kwargs)

    for option in reversed(_CONFIGURATION):
        wrapper = option(wrapper)
    return wrapper


def input_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """The rule selection and ``configuration_options``: the findings a picture marks are those
    ``check`` reports for the file."""
    wrapper = configuration_options(command)
    for option in reversed(_SELECTION_OPTIONS):
        wrapper = option(wrapper)
    return wrapper


@dataclass
class Loaded:
    """The input: its name as shown, its model (as far as it decoded), its findings, its bytes and
    the settings it was checked with."""

    display: str
    model: Model
    diagnostics: list
    data: bytes = b""
    settings: Any = None


def load(file: str, common: CommonOptions, findings: bool = True,
         partial: str = "the picture shows what was read") -> Loaded:
    """Read ``file`` (``-``: standard input), decode it and, if asked, check it; ``Failure`` if unreadable.
    A file that does not decode fully is named on standard error, with ``partial`` saying what is drawn."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.engine import check_model
    from avalint.format.decode import loads

    run = resolve(common)
    source = run.sources([file])[0]
    if source.is_stdin:
        data = sys.stdin.buffer.read()
    else:
        # Imported here for start-up time: only this path needs it.
        from avalint.core.reading import read_regular

        try:
            data, _ = read_regular(source.path, tree=source.tree)  # never a FIFO or a device
        except OSError as error:
            raise Failure(f"cannot read {file}: {error.strerror or error}") from None
    settings = run.settings_for(source)
    model = loads(data, max_texture_pixels=settings.options.max_texture_pixels)
    diagnostics = check_model(model, settings, source.display) if findings else []
    for texture in model.patches.textures.values():
        texture.release_pixels()  # what the rules decoded: the pictures decode one texture at a time
    if not model.complete:
        stopped = ", ".join(sorted({a.code for a in model.decode_failures}))
        click.echo(f"avalint: warning: {source.display} is not fully decoded ({stopped}); {partial}", err=True)
    return Loaded(source.display, model, diagnostics, data, settings)


def salvaged_bytes(data: bytes, max_texture_pixels: int) -> tuple[bytes, str] | None:
    """What ``fix --salvage`` would keep of a file that does not decode fully (computed, never
    written) and the note a picture of it carries; None when salvage keeps nothing."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.errors import VerificationError
    from avalint.core.wording import plural
    from avalint.repair.salvage import salvage_bytes

    try:
        kept, report = salvage_bytes(data, max_texture_pixels=max_texture_pixels)
    except VerificationError:
        return None
    if kept is None:
        return None
    stopped = ", ".join(sorted({d.code for d in report.damage}))
    what = "as salvage restores it" if report.outcome == "restored" else "what salvage keeps"
    patches = "? patches" if report.kept.patches is None else plural(report.kept.patches, "patch", "patches")
    return kept, f"damaged ({stopped}): {what}, {patches}"


def write_png(path: str, data: bytes) -> None:
    """``path`` (``-``: standard output) gets ``data``, whole or not at all."""
    if path == "-":
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()
        return
    # Imported here for start-up time: only this path needs it.
    from avalint.core.writing import WriteError, write_atomic

    try:
        write_atomic(path, data)
    except (WriteError, OSError) as error:
        raise Failure(str(error) if isinstance(error, WriteError) else f"cannot write {path}: {error}") from None


def write_into(directory: str, name: str, data: bytes) -> str:
    """``directory/name`` gets ``data`` through a temporary file and a rename (a link there is replaced,
    never written through); returns the path."""
    # Imported here for start-up time: only this path needs it.
    import tempfile

    path = os.path.join(directory, name)
    try:
        fd, temporary = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=directory)
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
                os.fchmod(handle.fileno(), _new_file_mode())
            os.replace(temporary, path)
        except BaseException:
            os.unlink(temporary)
            raise
    except OSError as error:
        raise Failure(f"cannot write {path}: {error.strerror or error}") from None
    return path


def _new_file_mode() -> int:
    """What ``open(path, 'wb')`` would give a new file: 0o666 less the umask."""
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask

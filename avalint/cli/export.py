"""``avalint export PATH… [-o FILE|DIR/]``: AVA files as glTF 2.0 (SPEC §10, R17).

``robot.ava`` becomes ``robot.glb`` beside it, or ``-o FILE`` (one input; its
suffix ``.glb`` or ``.gltf`` picks the container), or ``DIR/robot.glb`` with
``-o DIR/``. Directories are walked as ``check`` walks them. An existing output
is replaced only with ``--force``, and never through a link or over anything but
a regular file that is still as it was when looked at. Exit status 0 when every
file was exported whole, 1 when a patch was left out, 2 when a file could not be
exported (not fully decoded, unreadable, not written).
"""

from __future__ import annotations

import os
import stat
import sys
from dataclasses import dataclass, field

import click

from avalint.api import exported
from avalint.cli.common import CommonOptions, Failure, reporting_errors, resolve, worker_count
from avalint.core.errors import ModelError, WriteError
from avalint.core.reading import kind_of
from avalint.core.writing import snapshot, write_atomic, write_new
from avalint.repair.export import DEFAULT_TESSELLATION, MAX_TESSELLATION, container_for
from avalint.workspace.checking import read_input
from avalint.workspace.pipeline import each_in_workers


@dataclass
class _Outcome:
    """One input's export: its bytes, or why there are none; what was left out; notes."""

    data: bytes | None = None
    error: str | None = None
    left_out: list[tuple[int, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("paths", nargs=-1, required=True, type=click.Path())
@click.option("-o", "--output", "output", metavar="FILE|DIR/", default=None,
              help="Write to FILE (one input; .glb or .gltf) or into DIR/ [default: beside each input, NAME.glb].")
@click.option("--tessellation", "tessellation", type=click.IntRange(1, MAX_TESSELLATION),
              default=DEFAULT_TESSELLATION, show_default=True, metavar="N",
              help="Each patch becomes an (N+1) x (N+1) grid of samples of its surface.")
@click.option("--force", "force", is_flag=True, help="Replace an output file that exists already.")
@click.option("-j", "--jobs", "jobs", type=click.IntRange(min=0), default=1, show_default=True,
              help="Files to export at a time (0: one per CPU). Output order does not depend on it.")
@click.option("-v", "--verbose", "verbose", is_flag=True, help="Show the traceback of an internal error.")
def export(paths, output, tessellation, force, jobs, verbose):
    """Export AVA files (or the *.ava files under directories) as glTF 2.0 for Blender, three.js and others."""
    with reporting_errors(verbose):
        status = _export(paths, output, tessellation, force, jobs)
    sys.exit(status)


def _export(paths: tuple[str, ...], output: str | None, tessellation: int, force: bool, jobs: int) -> int:
    run = resolve(CommonOptions(jobs=jobs))
    sources = run.sources(paths)
    into = _output_folder(output, len(sources))
    targets = [_target(source, output, into) for source in sources]
    cap = run.options.max_archive_member
    work = [(source, target, tessellation, cap) for source, target in zip(sources, targets, strict=True)]
    statuses: list[int] = []
    claimed: set[str] = set()

    def done(index: int, outcome) -> None:
        source, target, *_ = work[index]
        if not isinstance(outcome, _Outcome):  # the worker raised or died: a report with its status
            outcome = _Outcome(error=f"not exported ({outcome.status}): {outcome.status_detail}")
        statuses.append(_report(source.display, target, outcome, force, claimed))

    workers = worker_count(jobs)
    if workers <= 1 or len(work) <= 1:
        for index, item in enumerate(work):
            done(index, _export_one(*item))
    else:  # the run's watched workers, as check and fix use them; outcomes in input order
        each_in_workers(_export_one, work, workers, done)
    return max(statuses, default=0)


def _output_folder(output: str | None, inputs: int) -> bool:
    """Whether ``-o`` names a folder (made if missing); a ``Failure`` when it names a file it cannot be."""
    into = output is not None and (output.endswith(("/", os.sep)) or os.path.isdir(output))
    if output is not None and not into:
        if inputs != 1:
            raise Failure(f"-o {output} names one file, but {inputs} inputs were given; use -o DIR/")
        if container_for(output) is None:
            raise Failure(f"-o {output}: the output's suffix must be .glb or .gltf")
    if into:
        assert output is not None
        try:
            os.makedirs(output, exist_ok=True)
        except OSError as error:
            raise Failure(f"cannot create {output}: {error.strerror or error}") from None
    return into


def _target(source, output: str | None, into: bool) -> str | None:
    """Where a source's export goes, or None when it has no place of its own (standard input, a member)."""
    if output is not None and not into:
        return output
    if source.path is None or source.member is not None:
        base = os.path.basename(source.display.rstrip("/")) if source.member is not None else None
        if not into or not base:
            return None
        return os.path.join(output or ".", os.path.splitext(base)[0] + ".glb")
    stem = os.path.splitext(os.path.basename(source.path))[0] + ".glb"
    return os.path.join(output, stem) if into and output else os.path.join(os.path.dirname(source.path), stem)


def _export_one(source, target: str | None, tessellation: int, member_cap: int) -> _Outcome:
    """Read, decode and export one source (in a worker with -j)."""
    if target is None:
        return _Outcome(error="no output file for it: name one with -o FILE (or -o DIR/)")
    try:
        data = read_input(source, member_cap)  # as check reads it: never a FIFO, a member counted as read
    except OSError as error:
        return _Outcome(error=f"cannot read it: {error.strerror or error}")
    try:
        result = exported(data, name=source.display, tessellation=tessellation,
                          container=container_for(target) or "glb")
    except ModelError as error:
        return _Outcome(error=str(error))
    return _Outcome(result.data, None, result.left_out, result.notes)


def _report(display: str, target: str | None, outcome: _Outcome, force: bool, claimed: set[str]) -> int:
    for note in outcome.notes:
        click.echo(f"{display}: {note}", err=True)
    for patch, why in outcome.left_out:
        click.echo(f"{display}: patch {patch} left out: {why}", err=True)
    if outcome.data is None or target is None:
        click.echo(f"{display}: {outcome.error}", err=True)
        return 2
    key = os.path.realpath(target)
    if key in claimed:
        click.echo(f"{display}: not exported: {target} is written by another input of this run", err=True)
        return 2
    claimed.add(key)
    try:
        write_export(target, outcome.data, force=force)
    except WriteError as error:
        click.echo(f"{display}: {error}", err=True)
        return 2
    left = f", {len(outcome.left_out)} patch{'es' if len(outcome.left_out) != 1 else ''} left out" \
        if outcome.left_out else ""
    click.echo(f"Exported {display} to {target}{left}", err=True)
    return 1 if outcome.left_out else 0


def write_export(target: str, data: bytes, *, force: bool) -> None:
    """Write ``data`` to ``target`` through the safe writing layer: a new file created without following
    links; an existing one only with ``force``, only a regular file (no link, no FIFO), and only if it
    has not changed since it was looked at."""
    try:
        info = os.lstat(target)
    except FileNotFoundError:
        write_new(target, data)
        return
    except OSError as error:
        raise WriteError(f"{target} was not written: {error.strerror or error}") from None
    if stat.S_ISLNK(info.st_mode):
        raise WriteError(f"{target} is a symbolic link; not written. Remove it, or write elsewhere with -o FILE")
    if not stat.S_ISREG(info.st_mode):
        raise WriteError(f"{target} is {kind_of(info.st_mode)}, not a regular file; not written")
    if not force:
        raise WriteError(f"{target} already exists; not overwritten (use --force to replace it)")
    try:
        before = snapshot(target)
    except OSError as error:
        raise WriteError(f"{target} was not written: {error.strerror or error}") from None
    write_atomic(target, data, expect=before)

"""``avalint clean``: remove the result cache (like ``ruff clean``).

The cache directory ``check`` would use (``--cache-dir``, ``AVALINT_CACHE_DIR``,
else ``.avalint_cache`` in the project root) goes away, and so does every
``.avalint_cache`` under the working directory. Only what avalint writes is
deleted: a directory counts as a cache only when its ``CACHEDIR.TAG`` is the one
avalint writes, inside it only the entries, markers and temporary files avalint
names are removed (anything else, and the directories holding it, stay), and no
link is followed: a link named like a cache, or inside one, is left alone.
"""

from __future__ import annotations

import os
from pathlib import Path

import click

from avalint.cli.common import CommonOptions, reporting_errors, resolve

MARKERS = ("CACHEDIR.TAG", ".gitignore", "last-prune")


@click.command("clean")
@click.option("--cache-dir", "cache_dir", metavar="DIR", envvar="AVALINT_CACHE_DIR",
              help="Also remove the cache kept in DIR [default: .avalint_cache in the project root].")
@click.option("--config", "config", metavar="PATH", type=click.Path(dir_okay=False),
              help="The configuration file whose project root holds the cache.")
@click.option("--isolated", is_flag=True, help="Read no configuration file: the project root is the current directory.")
@click.option("-q", "--quiet", count=True, help="Say nothing.")
def clean(cache_dir, config, isolated, quiet) -> None:
    """Remove avalint's caches: the project's and every .avalint_cache under the current directory."""
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.cache import CACHE_DIR

    common = CommonOptions(config=config, isolated=isolated, quiet=quiet)
    with reporting_errors(common.verbose):
        run = resolve(common)
        found: list[str | Path] = [run.cache_directory(cache_dir), *_caches_under(Path.cwd(), CACHE_DIR)]
        removed = 0
        for directory in dict.fromkeys(os.path.abspath(d) for d in found):
            if _remove_cache(directory):
                removed += 1
                if common.quiet == 0:
                    click.echo(f"Removing cache at: {directory}", err=True)
        if common.quiet == 0 and not removed:
            click.echo("avalint: no cache to remove", err=True)


def _caches_under(top: Path, name: str) -> list[str]:
    """Every directory called ``name`` below ``top``, walked without following links."""
    found = []
    for directory, subdirectories, _ in os.walk(top, followlinks=False):
        if name in subdirectories:
            found.append(os.path.join(directory, name))
            subdirectories.remove(name)
        subdirectories[:] = [d for d in subdirectories if d not in (".git", ".hg", ".svn")]
    return found


def _remove_cache(path: str) -> bool:
    """Delete what avalint wrote in the cache at ``path``, and the directories once empty;
    False when it is not avalint's cache. Every directory is opened without following
    links and everything is done relative to it, so nothing outside the cache is touched."""
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.cache import DIRECTORY, ENTRIES, OURS

    parent_path, name = os.path.split(os.path.abspath(path))
    try:
        parent = os.open(parent_path, DIRECTORY & ~getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return False
    try:
        try:
            folder = os.open(name, DIRECTORY, dir_fd=parent)
        except OSError:
            return False  # missing, a link or not a directory
        try:
            if not _is_ours(folder):
                return False
            try:
                entries = os.open(ENTRIES, DIRECTORY, dir_fd=folder)
            except OSError:
                entries = None
            if entries is not None:
                try:
                    _unlink_ours(entries, OURS.fullmatch)
                finally:
                    os.close(entries)
                _rmdir(ENTRIES, folder)
            _unlink_ours(folder, lambda entry: entry in MARKERS)
        finally:
            os.close(folder)
        _rmdir(name, parent)
        return True
    finally:
        os.close(parent)


def _is_ours(folder: int) -> bool:
    """Whether the directory holds avalint's CACHEDIR.TAG (a regular file, its text as avalint writes it)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.reading import open_regular, read_fd
    from avalint.workspace.cache import CACHEDIR_TAG

    try:
        fd, _ = open_regular("CACHEDIR.TAG", follow=False, dir_fd=folder)
    except OSError:
        return False
    try:
        return read_fd(fd, len(CACHEDIR_TAG) + 1) == CACHEDIR_TAG.encode()
    except OSError:
        return False
    finally:
        os.close(fd)


def _unlink_ours(folder: int, ours) -> None:
    """Remove the regular files (never links, never directories) of ``folder`` that ``ours`` names."""
    # Imported here for start-up time: only this path needs it.
    from avalint.workspace.cache import _unlink as unlink

    try:
        with os.scandir(folder) as listing:
            names = [entry.name for entry in listing if ours(entry.name) and entry.is_file(follow_symlinks=False)]
    except OSError:
        return
    for name in names:
        unlink(name, folder)


def _rmdir(name: str, parent: int) -> None:
    try:
        os.rmdir(name, dir_fd=parent)
    except OSError:
        pass  # not empty: something avalint did not write is kept

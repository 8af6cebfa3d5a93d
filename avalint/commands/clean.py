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
import stat
from pathlib import Path

import click

from avalint.commands.common import CommonOptions, reporting_errors, resolve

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
    from avalint.cache import CACHE_DIR

    common = CommonOptions(config=config, isolated=isolated, quiet=quiet)
    with reporting_errors(common.verbose):
        run = resolve(common)
        found = [run.cache_directory(cache_dir), *_caches_under(Path.cwd(), CACHE_DIR)]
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


def _is_real_directory(path: str) -> bool:
    try:
        return stat.S_ISDIR(os.lstat(path).st_mode)
    except OSError:
        return False


def _is_ours(directory: str) -> bool:
    """A real directory whose CACHEDIR.TAG is avalint's (the signature line and avalint's comment)."""
    from avalint.cache import CACHEDIR_TAG

    tag = os.path.join(directory, "CACHEDIR.TAG")
    if not _is_real_directory(directory) or not stat.S_ISREG(_lstat_mode(tag)):
        return False
    try:
        with open(tag, encoding="utf-8", errors="replace") as handle:
            return handle.read(len(CACHEDIR_TAG) + 1) == CACHEDIR_TAG
    except OSError:
        return False


def _lstat_mode(path: str) -> int:
    try:
        return os.lstat(path).st_mode
    except OSError:
        return 0


def _remove_cache(directory: str) -> bool:
    """Delete what avalint wrote in ``directory`` and the directory if then empty; False when it is not a cache."""
    from avalint.cache import ENTRIES

    if not _is_ours(directory):
        return False
    entries = os.path.join(directory, ENTRIES)
    if _is_real_directory(entries):
        _unlink_ours(entries, lambda name: name.endswith((".json", ".tmp")))
        _rmdir(entries)
    _unlink_ours(directory, lambda name: name in MARKERS)
    _rmdir(directory)
    return True


def _unlink_ours(directory: str, ours) -> None:
    """Remove the regular files (never links, never directories) of ``directory`` that ``ours`` names."""
    try:
        with os.scandir(directory) as listing:
            names = [entry.name for entry in listing if ours(entry.name) and entry.is_file(follow_symlinks=False)]
    except OSError:
        return
    for name in names:
        try:
            os.unlink(os.path.join(directory, name))
        except OSError:
            continue


def _rmdir(directory: str) -> None:
    try:
        os.rmdir(directory)
    except OSError:
        pass  # not empty: something avalint did not write is kept


"""The one walk of a directory tree, and the one link policy every walk follows (SPEC §4, §7).

A walk — of a directory on disk, of a ``file://`` URL (the same walk), or of any
fsspec file system that reports links — never follows a directory link (no
cycles), and keeps a link to a file only when its target resolves inside the
walked tree (ruff's rule): a repository cannot make avalint read, show or rewrite
a file outside it. A link kept is reported under the path it leads to, so that a
file met by its own name and by a link is checked once, under its own name.

Any entry named ``*.ava`` that is not a directory is kept: a FIFO, a socket or a
device is then AVA100 when read (``reading.read_regular`` refuses it without
waiting on it), never skipped in silence. Archives met by a walk are not opened;
the walk counts them so that the run can name them.
"""

from __future__ import annotations

import os
import posixpath
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from avalint.core.reading import inside
from avalint.workspace.config import components, entry_excluded, relative_to_root
from avalint.workspace.inputs import SUFFIX, Source, archive_named, display

# The exclude globs in force in a directory and the directory they are relative to.
Rules = Callable[[str], tuple[tuple[str, ...], Path]]


@dataclass
class Skipped:
    """What walks met and did not open: archives (their shown names, in the order met)."""

    archives: list[str] = field(default_factory=list)


def link_kept(target: str, tree: str) -> bool:
    """The link policy: a link to a file is kept when its resolved ``target`` lies inside ``tree``."""
    return inside(target, tree)


def remote_link_kept(directory: str, info: dict, root: str) -> bool:
    """The link policy for a file system that reports links (an fsspec ``info`` with ``islink`` or
    type ``link``): kept only when its destination, taken from ``directory``, lies inside ``root``.
    A link whose destination it does not say is not kept."""
    if not (info.get("islink") or info.get("type") == "link"):
        return True
    destination = info.get("destination")
    if not isinstance(destination, str) or not destination:
        return False
    target = posixpath.normpath(posixpath.join(directory, destination))
    base = posixpath.normpath(root)
    return target == base or target.startswith(base.rstrip("/") + "/")


def walk_tree(top: str, rules: Rules, skipped: Skipped | None = None,
              shown: Callable[[str], str] = display) -> Iterator[Source]:
    """``*.ava`` entries under ``top``, sorted, files of a directory before its subdirectories; each
    directory's entries tested against the exclude globs ``rules`` gives for it; each shown by
    ``shown`` of its path (a URL walk names them by URL)."""
    tree = os.path.realpath(top)
    stack = [top]
    while stack:
        directory = stack.pop()
        try:
            with os.scandir(directory) as listing:
                entries = sorted(listing, key=lambda entry: entry.name)
        except OSError as error:
            yield Source(shown(directory), directory, error)
            continue
        subdirectories: list[str] = []
        yield from _entries((top, tree), directory, entries, rules, subdirectories, skipped, shown)
        stack.extend(reversed(subdirectories))


def _entries(walked: tuple[str, str], directory: str, entries: list[os.DirEntry], rules: Rules,
             subdirectories: list[str], skipped: Skipped | None, shown: Callable[[str], str]) -> Iterator[Source]:
    """The sources of one directory's ``entries``; its subdirectories appended to ``subdirectories``.
    ``walked``: the top as named, and resolved."""
    top, tree = walked
    patterns, root = rules(directory)
    within = components(relative_to_root(directory, root))  # once a directory, not once a file
    resolved_directory = os.path.realpath(directory)  # once a directory: an entry that is no link adds its name
    for entry in entries:
        path = os.path.join(directory, entry.name)
        try:
            is_dir = entry.is_dir(follow_symlinks=False)
            is_link = entry.is_symlink()
            resolved = os.path.realpath(path) if is_link else os.path.join(resolved_directory, entry.name)
            if is_link and (entry.is_dir() or not link_kept(resolved, tree)):
                continue  # a directory link is never followed; a link out of the tree is never read
        except OSError as error:
            yield Source(shown(path), path, error, tree=tree)
            continue
        # Only the entry itself is tested: the directories above it, down from
        # ``top``, were tested (with these patterns) before the walk entered them.
        if entry_excluded(patterns, within, entry.name):
            continue
        if is_dir:
            subdirectories.append(path)
        elif entry.name.lower().endswith(SUFFIX):
            yield _found(path, resolved, walked, is_link, shown)
        elif skipped is not None and archive_named(entry.name) and not is_link:
            skipped.archives.append(shown(path))


def _found(path: str, resolved: str, walked: tuple[str, str], is_link: bool, shown: Callable[[str], str]) -> Source:
    """A file the walk keeps. A link that leads to a ``*.ava`` file of the tree is shown by that file's
    path below the top as named (the walk meets that file by its own name too: it is checked once, under
    that name); a link to a file of another name, or a broken one, by its own (reading it says what it is)."""
    top, tree = walked
    if is_link and resolved.lower().endswith(SUFFIX) and os.path.lexists(resolved):
        real = os.path.join(top, os.path.relpath(resolved, tree))
        return Source(shown(real), real, tree=tree, resolved=resolved, link=shown(path))
    return Source(shown(path), path, tree=tree, resolved=resolved)

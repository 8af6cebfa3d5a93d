"""Which files a run looks at (SPEC §4): named files, ``*.ava`` under named directories, ``-``.

Paths named on the command line are always checked, like ruff's; ``exclude``
prunes what a directory walk finds, and with ``force_exclude`` (``--force-exclude``,
which the pre-commit hooks pass, since pre-commit names every file) the named
files too, and ``--stdin-filename`` for standard input. The order is
deterministic: the paths as given, each directory walked in sorted order. A
path that cannot be listed is kept with its error so the run reports it
(AVA100) and goes on.

A walk never follows a directory link (no cycles), and keeps a link to a file
only when its target resolves inside the walked directory (ruff's rule): a
repository cannot make avalint read, show or rewrite a file outside it. Each
file found remembers that directory (``Source.tree``) so that reading it checks
again, on the descriptor opened, that it is still inside. A path named on the
command line is the user's choice and is followed wherever it leads.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from avalint.workspace.config import components, entry_excluded, glob_matches, relative_to_root
from avalint.workspace.settings import DEFAULT_EXCLUDES as DEFAULT_EXCLUDES  # declared with the settings

SUFFIX = ".ava"
# Named on the command line, these are read as archives of .ava members (avalint.workspace.sources).
ARCHIVE_SUFFIXES = (".zip", ".tar", ".tar.gz", ".tgz", ".tar.xz", ".txz")
STDIN = "-"
# Never walked into: version-control metadata holds old copies, not the project's files.
ALWAYS_EXCLUDED = (".git", ".hg", ".svn")


@dataclass(frozen=True)
class Source:
    """One input: ``path`` on disk (None for standard input), shown as ``display``.

    ``tree``: the resolved directory a walk found it in (None for a named path).
    ``resolved``: the path resolved, when the walk knows it (it resolves each directory once).
    """

    display: str
    path: str | None
    error: OSError | None = None
    member: object = None  # an ``avalint.workspace.sources.Member`` (inside an archive) or ``Remote`` (a URL)
    tree: str | None = None
    resolved: str | None = None

    @property
    def is_stdin(self) -> bool:
        return self.path is None


def _display(path: str) -> str:
    return os.path.normpath(path)


def _depth(relative: str) -> int:
    return len([part for part in relative.split("/") if part not in ("", ".")])


# The exclude globs in force in a directory and the directory they are relative to: the
# closest configuration's (SPEC §5 hierarchy, ``Run.exclusion``).
Scope = Callable[[str], tuple[tuple[str, ...], Path]]


def excluded(path: str, patterns: Iterable[str], root: Path, top: str | None = None) -> bool:
    """True when ``exclude`` names ``path`` or a directory between ``top`` and it."""
    relative = relative_to_root(path, root)
    skip = 0
    if top is not None:
        above = relative_to_root(top, root)
        # A walk that started above the configuration's directory tests every component below it.
        skip = 0 if os.path.isabs(above) and not os.path.isabs(relative) else _depth(above)
    return any(glob_matches(pattern, relative, skip) for pattern in patterns)


def iter_sources(
    paths: Iterable[str],
    exclude: Iterable[str] = (),
    root: Path | None = None,
    stdin_name: str | None = None,
    force_exclude: bool = False,
    respect_gitignore: bool = False,
    scope: Scope | None = None,
) -> Iterator[Source]:
    """The inputs of a run, each once, in a deterministic order, one at a time: a URL's files as its
    listing finds them (checking starts before the listing ends), the local ones a run of named
    paths at a time.

    With ``respect_gitignore`` the files a directory walk finds (and, with
    ``force_exclude``, the named ones) that git ignores are left out, git asked
    once for each run of local paths. With ``scope`` each directory's entries are
    tested against the globs it gives for that directory (else ``exclude``,
    relative to ``root``).
    """
    root = (root or Path.cwd()).resolve()
    patterns = (*ALWAYS_EXCLUDED, *exclude)
    fixed: tuple[tuple[str, ...], Path] = (patterns, root)

    def rules(directory: str) -> tuple[tuple[str, ...], Path]:
        if scope is None:
            return fixed
        globs, base = scope(directory)
        return (*ALWAYS_EXCLUDED, *globs), base

    seen: set[str] = set()
    local: list[tuple[Source, bool]] = []  # found on disk, and whether .gitignore may take it out

    def new(source: Source) -> bool:
        if source.path is None or source.member:
            key = source.display
        else:
            key = source.resolved or os.path.realpath(source.path)
        fresh = key not in seen
        seen.add(key)
        return fresh

    for given in paths:
        if "://" in given and not os.path.exists(given):
            if force_exclude and _named_excluded(given, rules):
                continue
            yield from _unignored(local, root, respect_gitignore)
            local = []
            from avalint.workspace.sources import remote_sources

            yield from (source for source in remote_sources(given) if new(source))
        elif is_archive(given):
            # Named: its members are checked as a named file is, whatever git ignores (unless --force-exclude).
            if force_exclude and (_named_excluded(given, rules) or
                                  respect_gitignore and git_ignored([given], root)):
                continue
            yield from _unignored(local, root, respect_gitignore)
            local = []
            from avalint.workspace.sources import iter_members

            # As its listing finds them, as a URL's files are: a tar's headers take long to read.
            yield from (source for source in iter_members(given, _display(given)) if new(source))
        else:
            local += [(source, walked or force_exclude) for source, walked in
                      _named(given, rules, stdin_name, force_exclude) if new(source)]
    yield from _unignored(local, root, respect_gitignore)


def is_archive(given: str) -> bool:
    """Whether a path named on the command line is read as an archive of ``.ava`` members."""
    return given.lower().endswith(ARCHIVE_SUFFIXES) and not os.path.isdir(given) and os.path.isfile(given)


def _named_excluded(path: str, rules: Scope) -> bool:
    return excluded(path, *rules(os.path.dirname(os.path.abspath(path))))


def _named(given: str, rules: Scope, stdin_name: str | None, force_exclude: bool) -> Iterator[tuple[Source, bool]]:
    """The sources of one named local path, each with whether a directory walk found it."""
    if given == STDIN:
        if not (force_exclude and stdin_name and _named_excluded(stdin_name, rules)):
            yield Source(stdin_name or STDIN, None), False
    elif force_exclude and _named_excluded(given, rules):
        return
    elif os.path.isdir(given):
        yield from ((source, True) for source in _walk(given, rules))
    else:
        yield Source(_display(given), given), False


def _unignored(found: list[tuple[Source, bool]], root: Path, respect_gitignore: bool) -> Iterator[Source]:
    """``found`` without what git ignores of the sources it may take out (asked in one call)."""
    asked = [source.path for source, filtered in found if filtered and source.path is not None]
    ignored = git_ignored(asked, root) if respect_gitignore and asked else set()
    return (source for source, filtered in found if not (filtered and source.path in ignored))


def git_ignored(paths: list[str], root: Path) -> set[str]:
    """The ``paths`` git ignores, asked of git in one call, in the repository ``root`` is in;
    nothing outside a repository or without git. Names go to git as bytes, NUL-separated,
    so any file name (a newline, bytes that are not UTF-8) is asked about as it is."""
    toplevel = _git(["-C", os.fsencode(root), "rev-parse", "--show-toplevel"], None)
    if toplevel is None:
        return set()
    top = os.path.realpath(os.fsdecode(toplevel.rstrip(b"\n")))
    # The directory resolved, the name kept: a link is asked about as itself, not as its target.
    directories: dict[str, str] = {}  # each directory resolved once, however many files it holds
    for p in paths:
        parent = os.path.dirname(p)
        if parent not in directories:
            directories[parent] = os.path.realpath(os.path.abspath(parent))
    asked = {os.path.join(directories[os.path.dirname(p)], os.path.basename(p)): p for p in paths}
    inside = {name: path for name, path in asked.items() if name.startswith(top.rstrip(os.sep) + os.sep)}
    if not inside:
        return set()
    answer = _git(["-C", os.fsencode(top), "check-ignore", "--stdin", "-z"],
                  b"".join(os.fsencode(name) + b"\0" for name in inside))
    if answer is None:
        return set()
    return {inside[name] for name in map(os.fsdecode, answer.split(b"\0")) if name in inside}


def _git(arguments: list, stdin: bytes | None) -> bytes | None:
    """git's standard output, or None when git is missing or fails (exit 1 of check-ignore: nothing ignored)."""
    import subprocess

    try:
        done = subprocess.run([b"git", *arguments], input=stdin, capture_output=True, timeout=120, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    if done.returncode == 1 and stdin is not None:
        return b""
    return done.stdout if done.returncode == 0 else None


def _walk(top: str, rules: Scope) -> Iterable[Source]:
    """``*.ava`` files under ``top``, sorted, without following directory links or links out of ``top``;
    each directory's entries tested against the exclude globs ``rules`` gives for it."""
    from avalint.core.reading import inside

    tree = os.path.realpath(top)
    stack = [top]
    while stack:
        directory = stack.pop()
        patterns, root = rules(directory)
        try:
            with os.scandir(directory) as listing:
                entries = sorted(listing, key=lambda entry: entry.name)
        except OSError as error:
            yield Source(_display(directory), directory, error)
            continue
        subdirectories = []
        within = components(relative_to_root(directory, root))  # once a directory, not once a file
        resolved_directory = os.path.realpath(directory)  # once a directory: an entry that is no link adds its name
        for entry in entries:
            path = os.path.join(directory, entry.name)
            try:
                is_dir = entry.is_dir(follow_symlinks=False)
                # A link named *.ava into the tree is kept even when broken: reading it reports AVA100.
                is_link = entry.is_symlink()
                is_file = not is_dir and (entry.is_file() or is_link)
                resolved = os.path.realpath(path) if is_link else os.path.join(resolved_directory, entry.name)
                if is_file and is_link and not inside(resolved, tree):
                    continue
            except OSError as error:
                yield Source(_display(path), path, error, tree)
                continue
            # Only the entry itself is tested: the directories above it, down from
            # ``top``, were tested (with these patterns) before the walk entered them.
            if entry_excluded(patterns, within, entry.name):
                continue
            if is_dir:
                subdirectories.append(path)
            elif is_file and entry.name.lower().endswith(SUFFIX):
                yield Source(_display(path), path, tree=tree, resolved=resolved)
        # Files of a directory first, then its subdirectories in name order.
        stack.extend(reversed(subdirectories))

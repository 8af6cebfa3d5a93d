"""Which files a run looks at (SPEC §4): named files, ``*.ava`` under named directories, ``-``.

Paths named on the command line are always checked, like ruff's; ``exclude``
prunes what a directory walk finds, and with ``force_exclude`` (``--force-exclude``,
which the pre-commit hooks pass, since pre-commit names every file) the named
files too, and ``--stdin-filename`` for standard input. The order is
deterministic: the paths as given, each directory walked in sorted order. A
path that cannot be listed is kept with its error so the run reports it
(AVA100) and goes on.

A directory is walked by ``walking.walk_tree``, whose link policy every walk
follows: a directory link is never followed (no cycles), a link to a file is
kept only when its target resolves inside the walked directory (ruff's rule), and
is then checked once, under the path it leads to. A repository cannot make
avalint read, show or rewrite a file outside it. Each file found remembers that
directory (``Source.tree``) so that reading it checks again, on the descriptor
opened, that it is still inside. A path named on the command line is the user's
choice and is followed wherever it leads. Archives a walk meets are not opened
(named on the command line, they are: ``avalint.workspace.archives``); the run
is told how many, and which.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from avalint.workspace.archives import MAX_ARCHIVE_BYTES, Member, iter_members
from avalint.workspace.config import glob_matches, relative_to_root
from avalint.workspace.inputs import ARCHIVE_SUFFIXES, STDIN, SUFFIX, Source, archive_named, display
from avalint.workspace.settings import DEFAULT_EXCLUDES as DEFAULT_EXCLUDES  # declared with the settings
from avalint.workspace.sources import remote_sources
from avalint.workspace.walking import Skipped, walk_tree

__all__ = ["ALWAYS_EXCLUDED", "ARCHIVE_SUFFIXES", "DEFAULT_EXCLUDES", "STDIN", "SUFFIX", "Scope", "Source",
           "excluded", "git_ignored", "is_archive", "iter_sources"]

# Never walked into: version-control metadata holds old copies, not the project's files.
ALWAYS_EXCLUDED = (".git", ".hg", ".svn")
Notice = Callable[[str], None]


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
    *,
    archive_bytes: int | None = None,
    notice: Notice | None = None,
    verbose: Notice | None = None,
) -> Iterator[Source]:
    """The inputs of a run, each once, in a deterministic order, one at a time: a URL's files and an
    archive's members as their listing finds them (checking starts before the listing ends), the
    local ones a run of named paths at a time.

    With ``respect_gitignore`` the files a directory walk finds (and, with
    ``force_exclude``, the named ones) that git ignores are left out, git asked
    once for each run of local paths. With ``scope`` each directory's entries are
    tested against the globs it gives for that directory (else ``exclude``,
    relative to ``root``). ``archive_bytes`` bounds what an archive named may
    decompress (``max-archive-bytes``). ``notice`` is told what the run should
    warn of (archives a walk did not open, names an archive holds twice);
    ``verbose`` what ``-v`` says (a file met through a link).
    """
    return _Discovery(exclude, (root or Path.cwd()).resolve(), stdin_name, force_exclude, respect_gitignore,
                      scope, archive_bytes, notice, verbose).run(paths)


class _Discovery:
    """One run's discovery: what it has yielded, and the local sources it holds for git to filter."""

    def __init__(self, exclude: Iterable[str], root: Path, stdin_name: str | None, force_exclude: bool,
                 respect_gitignore: bool, scope: Scope | None, archive_bytes: int | None,
                 notice: Notice | None, verbose: Notice | None) -> None:
        self.fixed: tuple[tuple[str, ...], Path] = ((*ALWAYS_EXCLUDED, *exclude), root)
        self.root, self.stdin_name, self.scope = root, stdin_name, scope
        self.force_exclude, self.respect_gitignore = force_exclude, respect_gitignore
        self.archive_bytes = MAX_ARCHIVE_BYTES if archive_bytes is None else archive_bytes
        self.notice, self.verbose = notice, verbose
        self.seen: set[object] = set()
        self.local: list[tuple[Source, bool]] = []  # found on disk, and whether .gitignore may take it out
        self.skipped = Skipped()

    def rules(self, directory: str) -> tuple[tuple[str, ...], Path]:
        if self.scope is None:
            return self.fixed
        globs, base = self.scope(directory)
        return (*ALWAYS_EXCLUDED, *globs), base

    def new(self, source: Source) -> bool:
        """Whether ``source`` is met for the first time (a file by its resolved path, a member by where
        it lies in its archive, anything else by its name)."""
        key: object
        if isinstance(source.member, Member):
            key = (source.member.archive, source.member.at)
        elif source.path is None or source.member:
            key = source.display
        else:
            key = source.resolved or os.path.realpath(source.path)
        fresh = key not in self.seen
        self.seen.add(key)
        if source.link is not None and self.verbose is not None:
            self.verbose(f"{source.link} is a link to {source.display}: checked as {source.display}")
        return fresh

    def run(self, paths: Iterable[str]) -> Iterator[Source]:
        for given in paths:
            if "://" in given and not os.path.exists(given):
                yield from self.streamed(given, remote_sources(given) if self.named(given) else iter(()))
            elif is_archive(given):
                # Named: its members are checked as a named file is, whatever git ignores (unless --force-exclude).
                kept = self.named(given) and not (self.force_exclude and self.respect_gitignore
                                                  and git_ignored([given], self.root))
                members = iter_members(given, display(given), self.archive_bytes, self.notice)
                yield from self.streamed(given, members if kept else iter(()))
            else:
                self.local += [(source, walked or self.force_exclude) for source, walked in self.of_named(given)
                               if self.new(source)]
        yield from self.flush()
        self.tell_skipped()

    def named(self, given: str) -> bool:
        """Whether a named URL or archive is kept (``--force-exclude`` drops it when excluded)."""
        return not (self.force_exclude and _named_excluded(given, self.rules))

    def streamed(self, given: str, found: Iterator[Source]) -> Iterator[Source]:
        """The local sources held so far, then ``found`` as it comes (a listing takes long to read)."""
        yield from self.flush()
        yield from (source for source in found if self.new(source))

    def flush(self) -> Iterator[Source]:
        local, self.local = self.local, []
        return _unignored(local, self.root, self.respect_gitignore)

    def of_named(self, given: str) -> Iterator[tuple[Source, bool]]:
        """The sources of one named local path, each with whether a directory walk found it."""
        if given == STDIN:
            if not (self.force_exclude and self.stdin_name and _named_excluded(self.stdin_name, self.rules)):
                yield Source(self.stdin_name or STDIN, None), False
        elif self.force_exclude and _named_excluded(given, self.rules):
            return
        elif os.path.isdir(given):
            yield from ((source, True) for source in walk_tree(given, self.rules, self.skipped))
        else:
            yield Source(display(given), given), False

    def tell_skipped(self) -> None:
        archives = self.skipped.archives
        if archives and self.notice is not None:
            names = ", ".join(archives[:3]) + (f" and {len(archives) - 3} more" if len(archives) > 3 else "")
            counted = "1 archive" if len(archives) == 1 else f"{len(archives)} archives"
            self.notice(f"{counted} not opened ({names}): a directory walk checks only *.ava files; "
                        "name an archive to check its members")


def is_archive(given: str) -> bool:
    """Whether a path named on the command line is read as an archive of ``.ava`` members."""
    return archive_named(given) and not os.path.isdir(given) and os.path.isfile(given)


def _named_excluded(path: str, rules: Scope) -> bool:
    return excluded(path, *rules(os.path.dirname(os.path.abspath(path))))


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
    # Imported here for start-up time: only this path needs it.
    import subprocess

    try:
        done = subprocess.run([b"git", *arguments], input=stdin, capture_output=True, timeout=120, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    if done.returncode == 1 and stdin is not None:
        return b""
    return done.stdout if done.returncode == 0 else None

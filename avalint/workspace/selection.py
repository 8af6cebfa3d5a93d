"""Which of the files a run would look at it checks: ``--files-from``, ``--changed-since``, ``--shard``.

``--files-from FILE`` (``-``: standard input) adds the paths listed there, one a
line or NUL-separated (``-0``); ``--changed-since REV`` keeps the ``.ava`` files
that differ between REV's merge base with HEAD and the working tree (untracked
ones included, deleted ones left out), as git reports them; ``--shard K/N`` keeps
the K-th of N disjoint shares, chosen last by a stable hash of each file's name
(relative to the project root, SPEC §5, with ``/``), so adding a file moves only
that file. Everything that goes wrong is a ``SelectionError`` (exit status 2).
"""

from __future__ import annotations

import hashlib
import os
import stat
import subprocess
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path

from avalint.core.reading import NotRegularFile, kind_of, read_fd
from avalint.workspace.config import components, entry_excluded, relative_to_root
from avalint.workspace.discovery import ALWAYS_EXCLUDED, STDIN, SUFFIX, Scope, Source, excluded

FETCH_ADVICE = (
    "fetch the history first (actions/checkout with `fetch-depth: 0`, or `git fetch --unshallow`)"
)


class SelectionError(Exception):
    """The files to check could not be chosen: exit status 2, with what to do."""


def parse_shard(text: str) -> tuple[int, int]:
    """``"K/N"`` -> (K, N) with 1 <= K <= N."""
    left, slash, right = text.partition("/")
    if slash and left.strip().isdigit() and right.strip().isdigit():
        k, n = int(left), int(right)
        if 1 <= k <= n:
            return k, n
    raise SelectionError(f"--shard {text}: expected K/N with 1 <= K <= N, such as 1/4")


def shard_key(source: Source, root: Path) -> str:
    """The name a file is sharded by: its path relative to the project root, else the name shown."""
    if source.path is None or "!" in source.display or "://" in source.display:
        return source.display
    return relative_to_root(source.path, root)


def in_shard(key: str, k: int, n: int) -> bool:
    digest = hashlib.sha256(key.encode("utf-8", "surrogateescape")).digest()
    return int.from_bytes(digest[:8], "big") % n == k - 1


def read_list(name: str, null: bool) -> list[str]:
    """The paths listed in ``name`` (``-``: standard input), empty lines left out."""
    try:
        if name == STDIN:
            data = sys.stdin.buffer.read()
        else:
            data = _read_list_file(name)
    except OSError as error:
        raise SelectionError(f"--files-from {name}: cannot read it: {error.strerror or error}") from None
    parts = data.split(b"\0") if null else data.splitlines()
    return [os.fsdecode(part) for part in parts if part.strip()]


def _read_list_file(name: str) -> bytes:
    """A regular file, or a pipe (``--files-from <(git ls-files)``) read to its end; a device or a
    directory is refused (``reading.NotRegularFile``), never read until memory runs out."""
    fd = os.open(name, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0))
    try:
        info = os.fstat(fd)
        if stat.S_ISREG(info.st_mode):
            return read_fd(fd, info.st_size)
        if not stat.S_ISFIFO(info.st_mode):
            raise NotRegularFile(name, kind_of(info.st_mode))
        with os.fdopen(fd, "rb", closefd=False) as pipe:  # the user's own pipe: it ends when its writer does
            return pipe.read()
    finally:
        os.close(fd)


def _git(arguments: list[str], cwd: str) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(["git", *arguments], cwd=cwd, capture_output=True, check=False)
    except OSError as error:
        raise SelectionError(f"--changed-since needs git, which could not run: {error}") from None


def _shallow_or(revision: str, top: str, problem: str) -> SelectionError:
    shallow = _git(["rev-parse", "--is-shallow-repository"], top).stdout.strip() == b"true"
    if shallow:
        return SelectionError(f"--changed-since {revision}: this is a shallow clone without it; {FETCH_ADVICE}")
    return SelectionError(f"--changed-since {revision}: {problem}")


def changed_files(revision: str, cwd: str = ".") -> list[str]:
    """Absolute paths of the ``.ava`` files changed since ``revision``'s merge base with HEAD, sorted."""
    found = _git(["rev-parse", "--show-toplevel"], cwd)
    if found.returncode != 0:
        raise SelectionError(
            f"--changed-since {revision}: {os.path.abspath(cwd)} is not inside a git repository; "
            "run it in one, or name the files with --files-from"
        )
    top = os.fsdecode(found.stdout.strip())
    if _git(["rev-parse", "--verify", "--quiet", f"{revision}^{{commit}}"], top).returncode != 0:
        raise _shallow_or(revision, top, "no such revision; name a branch, tag or commit (git fetch it first)")
    base = _git(["merge-base", revision, "HEAD"], top)
    if base.returncode != 0:
        raise _shallow_or(revision, top, f"it has no common history with HEAD; {FETCH_ADVICE}")
    commit = base.stdout.strip().decode()
    names = _git(["diff", "--name-only", "-z", "--no-renames", "--diff-filter=d", commit, "--"], top).stdout
    untracked = _git(["ls-files", "-z", "--others", "--exclude-standard"], top).stdout
    paths = {
        os.path.join(top, os.fsdecode(name))
        for name in (names + b"\0" + untracked).split(b"\0")
        if name.lower().endswith(SUFFIX.encode())
    }
    return sorted(path for path in paths if os.path.lexists(path))


def _under(path: str, tops: Iterable[str]) -> bool:
    real = os.path.realpath(path)
    return any(real == top or real.startswith(top.rstrip(os.sep) + os.sep) for top in tops)


def keep_changed(sources: Iterable[Source], changed: list[str]) -> Iterator[Source]:
    """The sources git lists as changed (standard input stays), as they come."""
    wanted = {os.path.realpath(path) for path in changed}
    return (s for s in sources if s.path is None or os.path.realpath(s.path) in wanted)


def changed_sources(
    paths: Iterable[str],
    changed: list[str],
    exclude: Iterable[str],
    root: Path,
    stdin_name: str | None = None,
    scope: Scope | None = None,
) -> list[Source]:
    """The changed files under the directories and files named, left out as a walk from the root would
    leave them out: ``exclude`` (relative to ``root``), or with ``scope`` the globs in force in each
    directory on the way (its closest configuration's, SPEC §5 hierarchy)."""
    paths = tuple(paths)
    patterns = (*ALWAYS_EXCLUDED, *exclude)
    tops = [os.path.realpath(path) for path in paths if path != STDIN]
    sources = [Source(stdin_name or STDIN, None)] if STDIN in paths else []
    for path in changed:
        if not _under(path, tops):
            continue
        relative = relative_to_root(path, root)
        if scope is None or os.path.isabs(relative):
            left_out = excluded(path, patterns, root)
        else:
            left_out = _walked_past(str(root), relative, scope)
        if not left_out:
            sources.append(Source(os.path.relpath(path), path))
    return sources


def _walked_past(directory: str, relative: str, scope: Scope) -> bool:
    """Whether a walk down from ``directory`` skips the file ``relative`` to it: each entry on the way
    tested against the globs ``scope`` gives for the directory it is in, as ``discovery``'s walk tests it."""
    for name in relative.split("/"):
        globs, base = scope(directory)
        if entry_excluded((*ALWAYS_EXCLUDED, *globs), components(relative_to_root(directory, base)), name):
            return True
        directory = os.path.join(directory, name)
    return False


def shard(sources: Iterable[Source], k: int, n: int, root: Path) -> Iterator[Source]:
    """The sources of shard ``k`` of ``n``, as they come."""
    return (source for source in sources if in_shard(shard_key(source, root), k, n))

"""Opening the files avalint is asked to read, safely (docs/safety.md).

Every path a user or a repository names is opened here, never with a bare
``open``: without blocking (``O_NONBLOCK``, so a FIFO swapped in for a file
cannot hang a run), checked with ``fstat`` on the descriptor actually opened
(anything but a regular file is refused as "not a regular file": a device such
as ``/dev/zero`` is never read until memory runs out), and read to at most the
size ``fstat`` reported, whatever the file does meanwhile.
"""

from __future__ import annotations

import errno
import hashlib
import os
import stat

from avalint.core.errors import ReadError

CHUNK = 1 << 20


class NotRegularFile(ReadError):
    """The path names a FIFO, a device, a socket or a directory, not a regular file."""

    def __init__(self, path: str, kind: str) -> None:
        super().__init__(errno.EINVAL, f"not a regular file ({kind})", path)
        self.kind = kind


class OutsideTree(ReadError):
    """A symbolic link met in a directory walk leads out of the walked tree."""

    def __init__(self, path: str, tree: str) -> None:
        super().__init__(errno.EXDEV, f"a symbolic link to a file outside {tree}", path)


def kind_of(mode: int) -> str:
    """A file type in words, for messages."""
    for test, word in (
        (stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link"),
    ):
        if test(mode):
            return word
    return "not a regular file"


PROC_FD = "/proc/self/fd"
DELETED = " (deleted)"  # what Linux appends to the name of an open file unlinked since


def inside(path: str, tree: str) -> bool:
    """True when the resolved ``path`` is ``tree`` or below it (both as given: resolve them first)."""
    return path == tree or path.startswith(tree.rstrip(os.sep) + os.sep)


def open_regular(
    path: str | os.PathLike, *, follow: bool = True, dir_fd: int | None = None
) -> tuple[int, os.stat_result]:
    """A read-only descriptor of a regular file and its ``fstat``; ``OSError`` otherwise.

    ``follow=False`` refuses a symbolic link as the last component (``O_NOFOLLOW``).
    """
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)
    if not follow:
        flags |= os.O_NOFOLLOW
    fd = os.open(path, flags, dir_fd=dir_fd)
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise NotRegularFile(os.fspath(path), kind_of(info.st_mode))
    except BaseException:
        os.close(fd)
        raise
    return fd, info


def read_fd(fd: int, size: int) -> bytes:
    """At most ``size`` bytes from ``fd`` (fewer if the file shrank meanwhile).

    One read of the whole size comes first: a regular file then arrives in
    one buffer, not in pieces joined by a second copy of it.
    """
    first = os.read(fd, size) if size > 0 else b""
    if len(first) in (0, size):
        return first
    parts = [first]
    left = size - len(first)
    while left > 0:
        part = os.read(fd, min(left, CHUNK))
        if not part:
            break
        parts.append(part)
        left -= len(part)
    return b"".join(parts)


def read_regular(
    path: str | os.PathLike,
    *,
    tree: str | None = None,
    limit: int | None = None,
) -> tuple[bytes, os.stat_result]:
    """The bytes of a regular file (at most its ``fstat`` size) and that ``fstat``.

    ``tree``: the resolved directory a walk found the path in; a path that now
    resolves outside it (a link swapped in meanwhile) is refused. ``limit``: a
    larger file is refused with ``EFBIG``.
    """
    fd, info = open_regular(path)
    try:
        if tree is not None:
            _check_inside(path, tree, fd, info)
        if limit is not None and info.st_size > limit:
            raise OSError(errno.EFBIG, os.strerror(errno.EFBIG), os.fspath(path))
        return read_fd(fd, info.st_size), info
    finally:
        os.close(fd)


def sha256_of(data: bytes) -> str:
    """The SHA-256 of ``data`` (hex): what the ``report`` and ``sarif`` formats give for a file, and how a
    file read again is known to be the one checked."""
    return hashlib.sha256(data).hexdigest()


def read_again(path: str, size: int, sha256: str) -> bytes | None:
    """The file's bytes read again after its check, or None when they are not the ones checked (another
    size or SHA-256), or when it cannot be read any more: nothing is ever shown of bytes never checked."""
    try:
        data = read_regular(path, limit=size)[0]  # a FIFO or a device swapped in since is not read
    except OSError:
        return None
    return data if len(data) == size and sha256_of(data) == sha256 else None


def _check_inside(path: str | os.PathLike, tree: str, fd: int, opened: os.stat_result) -> None:
    """Refuse a file that is not, or no longer, the one inside ``tree`` that ``path`` resolves to.

    Where ``/proc/self/fd`` names what a descriptor opened (Linux), that name is the file's own
    resolved path when it was opened: one call, and no window between opening and resolving.
    """
    try:
        opened_as = os.readlink(f"{PROC_FD}/{fd}")
    except OSError:
        opened_as = None
    if opened_as is not None and opened_as.startswith(os.sep):
        if not inside(opened_as.removesuffix(DELETED), tree):
            raise OutsideTree(os.fspath(path), tree)
        return
    resolved = os.path.realpath(path)
    if not inside(resolved, tree):
        raise OutsideTree(os.fspath(path), tree)
    try:
        now = os.stat(resolved)
    except OSError:
        now = None
    if now is None or (now.st_dev, now.st_ino) != (opened.st_dev, opened.st_ino):
        raise OutsideTree(os.fspath(path), tree)

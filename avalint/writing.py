"""Atomic file writing for ``avalint fix`` (SPEC §7).

The new bytes go to a temporary file in the target's own directory (so the
rename never crosses a file system), are flushed and fsynced, get the target's
mode, and then replace the target with one ``os.replace``. A reader sees the old
file or the new one, never a mix; a failure at any step removes the temporary
file and leaves the target as it was.
"""

from __future__ import annotations

import os
import stat
import tempfile

from avalint.errors import WriteError


def snapshot(path: str | os.PathLike) -> os.stat_result:
    """The state of a file as read, to compare with before replacing it."""
    return os.stat(path)


def _same_file(before: os.stat_result, now: os.stat_result) -> bool:
    return (before.st_ino, before.st_dev, before.st_size, before.st_mtime_ns) == (
        now.st_ino, now.st_dev, now.st_size, now.st_mtime_ns,
    )


def _default_mode() -> int:
    """What ``open(path, 'w')`` would give a new file: 0o666 less the umask."""
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def _fsync_directory(directory: str) -> None:
    """Make the rename itself durable; not every platform or file system allows it."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def check_writable(path: str | os.PathLike) -> None:
    """Raise ``WriteError`` when an existing file is read-only.

    A rename would replace a read-only file without complaint (only the
    directory's permission matters), so its mode is checked first: a file
    nobody may write is not rewritten, even by root.
    """
    name = os.fspath(path)
    try:
        info = os.stat(name)
    except FileNotFoundError:
        return
    if not info.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH) or not os.access(name, os.W_OK):
        raise WriteError(
            f"{name} is read-only (mode {stat.S_IMODE(info.st_mode):04o}); not written. "
            "Make it writable (chmod u+w) or write the result elsewhere with -o FILE"
        )


def write_atomic(
    path: str | os.PathLike,
    data: bytes,
    *,
    expect: os.stat_result | None = None,
    mode: int | None = None,
) -> None:
    """Replace ``path`` with ``data`` atomically.

    ``expect`` is the ``snapshot`` taken when the file was read: if the file
    has since vanished or changed, nothing is written. ``mode`` defaults to the
    existing file's permission bits (or those of a new file). A symbolic link
    is followed: its target is replaced, the link stays.
    """
    name = os.fspath(path)
    target = os.path.realpath(name)
    directory = os.path.dirname(target)
    check_writable(target)
    if mode is None:
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            mode = _default_mode()
    try:
        fd, temporary = tempfile.mkstemp(prefix=f".{os.path.basename(target)}.", suffix=".tmp", dir=directory)
    except OSError as error:
        raise WriteError(f"{name} was not written: cannot create a temporary file in {directory}: {error.strerror or error}") from error
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
            os.fchmod(handle.fileno(), mode)
        if expect is not None:
            try:
                now = os.stat(target)
            except FileNotFoundError:
                raise WriteError(f"{name} was removed while it was being fixed; nothing was written") from None
            if not _same_file(expect, now):
                raise WriteError(f"{name} changed while it was being fixed; nothing was written: run avalint fix again")
        os.replace(temporary, target)
    except BaseException as error:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        if isinstance(error, OSError) and not isinstance(error, WriteError):
            raise WriteError(f"{name} was not written: {error.strerror or error}; the file is unchanged") from error
        raise
    _fsync_directory(directory)


def write_new(path: str | os.PathLike, data: bytes, *, mode: int | None = None) -> None:
    """Create ``path`` holding ``data``; refuse when anything exists there.

    ``O_CREAT | O_EXCL`` never follows a symbolic link, dangling or not, and
    never replaces a file, so the new bytes cannot reach through a link or over
    another file. A failure removes what was created.
    """
    name = os.fspath(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(name, flags, 0o600)
    except FileExistsError:
        raise WriteError(f"{name} already exists; not overwritten. Remove it, or write elsewhere with -o FILE"
                         ) from None
    except OSError as error:
        raise WriteError(f"{name} was not written: {error.strerror or error}") from error
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
            os.fchmod(handle.fileno(), _default_mode() if mode is None else mode)
    except BaseException as error:
        try:
            os.unlink(name)
        except OSError:
            pass
        if isinstance(error, OSError):
            raise WriteError(f"{name} was not written: {error.strerror or error}") from error
        raise
    _fsync_directory(os.path.dirname(os.path.abspath(name)))

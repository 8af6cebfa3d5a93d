"""Writing files for ``avalint fix`` and reports (SPEC §7, docs/safety.md).

The new bytes go to a temporary file in the target's own directory (so the
rename never crosses a file system), are flushed and fsynced, get the target's
owner, group and mode, and then replace the target with one ``os.replace``. A
reader sees the old file or the new one, never a mix; a failure at any step
removes the temporary file and leaves the target as it was.

Only a regular file is ever replaced: ``write_output`` writes to a FIFO or a
character device (``-o /dev/stdout``, ``-o /dev/null``) directly and refuses
anything else. A file fixed in place is compared with what was read just
before the rename (identity, size, mtime, and a hash of its bytes), so an edit
made meanwhile is never overwritten. A backup is created with ``O_EXCL`` and
``O_NOFOLLOW``: it never writes through a link and never replaces an earlier
backup (``NAME.orig``, then ``NAME.orig.1``, ``NAME.orig.2`` …).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import TypeVar

from avalint.core.errors import WriteError
from avalint.core.reading import CHUNK, inside, kind_of, open_regular, read_fd, read_regular

T = TypeVar("T")

MAX_BACKUPS = 1000
CREATE = (
    os.O_WRONLY | os.O_CREAT | os.O_EXCL
    | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
)

def _error(message: str, reason: str | None = None) -> WriteError:
    """A ``WriteError`` saying ``message``; ``reason`` (the bare cause, for short reports) as an attribute."""
    error = WriteError(message)
    error.reason = reason or message
    return error


@dataclass(frozen=True)
class Snapshot:
    """A file as read: its ``stat`` and the SHA-256 of its bytes, to compare with before replacing it."""

    info: os.stat_result
    digest: bytes


def _digest(data: bytes) -> bytes:
    return hashlib.sha256(data).digest()


def snapshot(path: str | os.PathLike, data: bytes | None = None, info: os.stat_result | None = None) -> Snapshot:
    """The state of a file as read (``data`` and ``info`` when the caller has them already)."""
    if data is None or info is None:
        data, info = read_regular(path)
    return Snapshot(info, _digest(data))


def _digest_of(path: str) -> tuple[os.stat_result, bytes]:
    fd, info = open_regular(path)
    try:
        digest = hashlib.sha256()
        while part := os.read(fd, CHUNK):
            digest.update(part)
    finally:
        os.close(fd)
    return info, digest.digest()


def _same_file(before: os.stat_result, now: os.stat_result) -> bool:
    return (before.st_ino, before.st_dev, before.st_size, before.st_mtime_ns) == (
        now.st_ino, now.st_dev, now.st_size, now.st_mtime_ns,
    )


def _as_read(name: str, read: Callable[[], T]) -> T:
    """``read()`` of the file being fixed; its vanishing or failing as a ``WriteError``."""
    try:
        return read()
    except FileNotFoundError:
        raise _error(f"{name} was removed while it was being fixed; nothing was written") from None
    except OSError as error:
        raise _error(f"{name} was not written: {error.strerror or error}; the file is unchanged") from error


def _compare(name: str, expect: Snapshot, now: os.stat_result, digest: bytes) -> None:
    if not _same_file(expect.info, now) or digest != expect.digest:
        raise _error(f"{name} changed while it was being fixed; nothing was written: run avalint fix again")


def _check_unchanged(name: str, target: str, expect: Snapshot) -> None:
    """Raise ``WriteError`` unless ``target`` still is, byte for byte, the file that was read."""
    _compare(name, expect, *_as_read(name, lambda: _digest_of(target)))


def read_unchanged(path: str | os.PathLike, expect: Snapshot) -> bytes:
    """The bytes of the file ``path`` read again, when they still are those of ``expect``; ``WriteError``
    otherwise (as ``write_atomic`` refuses to replace a file that changed)."""
    name = os.fspath(path)
    data, now = _as_read(name, lambda: read_regular(name))
    _compare(name, expect, now, _digest(data))
    return data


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
    """Raise ``WriteError`` when an existing file is read-only or not a regular file.

    A rename would replace a read-only file without complaint (only the
    directory's permission matters), so its mode is checked first: a file
    nobody may write is not rewritten, even by root.
    """
    name = os.fspath(path)
    try:
        info = os.stat(name)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(info.st_mode):
        raise _error(f"{name} is {kind_of(info.st_mode)}, not a regular file; not replaced", "not a regular file")
    if not info.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH) or not os.access(name, os.W_OK):
        raise _error(
            f"{name} is read-only (mode {stat.S_IMODE(info.st_mode):04o}); not written. "
            "Make it writable (chmod u+w) or write the result elsewhere with -o FILE",
            "read-only file",
        )


def check_link(path: str | os.PathLike, tree: str) -> None:
    """Raise ``WriteError`` when ``path`` is a symbolic link whose target is outside ``tree`` (resolved)."""
    name = os.fspath(path)
    if not os.path.islink(name):
        return
    target = os.path.realpath(name)
    if not inside(target, tree):
        raise _error(
            f"{name} is a symbolic link to {target}, outside {tree}; not written. "
            "Name the file itself to fix it, or write the result elsewhere with -o FILE",
            "symbolic link out of the tree",
        )


def _keep_owner(fd: int, info: os.stat_result | None) -> None:
    """Give the new file the owner and group of the one it replaces, as far as permitted."""
    if info is None:
        return
    now = os.fstat(fd)
    if (now.st_uid, now.st_gid) == (info.st_uid, info.st_gid):
        return
    for uid in (info.st_uid, -1):
        try:
            os.fchown(fd, uid, info.st_gid)
            return
        except OSError:
            continue


def _fill(fd: int, data: bytes, mode: int, owner: os.stat_result | None) -> None:
    """Write ``data`` to the new file ``fd``, durably, with its owner and mode (chown first: it clears set-id bits)."""
    with os.fdopen(fd, "wb", closefd=False) as handle:
        handle.write(data)
    _settle(fd, mode, owner)


def _settle(fd: int, mode: int, owner: os.stat_result | None) -> None:
    """Make the new file ``fd`` durable, then give it its owner and mode (chown first: it clears set-id bits)."""
    os.fsync(fd)
    _keep_owner(fd, owner)
    os.fchmod(fd, mode)


def _failed(name: str, error: OSError) -> WriteError:
    reason = error.strerror or str(error)
    return _error(f"{name} was not written: {reason}; the file is unchanged", reason)


class Staged:
    """New bytes for the regular file ``path`` (or a new file there), in a temporary file beside its
    target until ``commit`` replaces the target with it atomically; ``discard`` removes it.

    The bytes are written in pieces (``write``, as often as wanted: each replaces the last) and can be
    read back (``read``), so that what replaces the target is exactly what was read back and verified,
    and is never held whole in memory. Owner, group and mode are the target's (a new file gets the
    umask's mode, or ``mode``); a symbolic link is followed: its target is replaced, the link stays.
    Every failure is a ``WriteError``, after which the temporary file is gone and the target unchanged.
    """

    def __init__(self, path: str | os.PathLike, *, mode: int | None = None) -> None:
        self.name = os.fspath(path)
        self.target = os.path.realpath(self.name)
        self.directory = os.path.dirname(self.target)
        check_writable(self.target)
        try:
            self.owner: os.stat_result | None = os.stat(self.target)
        except FileNotFoundError:
            self.owner = None
        if mode is None:
            mode = _default_mode() if self.owner is None else stat.S_IMODE(self.owner.st_mode)
        self.mode = mode
        try:
            self.fd, temporary = tempfile.mkstemp(
                prefix=f".{os.path.basename(self.target)}.", suffix=".tmp", dir=self.directory
            )
        except OSError as error:
            reason = error.strerror or str(error)
            message = f"{self.name} was not written: cannot create a temporary file in {self.directory}: {reason}"
            raise _error(message, reason) from error
        self.temporary: str | None = temporary
        self.open = True

    def write(self, pieces: Iterable[bytes | memoryview]) -> None:
        """Make the temporary file hold the bytes of ``pieces``, in order, and nothing else."""
        with self._guarded(), os.fdopen(self.fd, "wb", closefd=False) as handle:
            handle.seek(0)
            for piece in pieces:
                handle.write(piece)
            handle.truncate()

    def read(self) -> bytes:
        """The bytes the temporary file holds."""
        with self._guarded():
            os.lseek(self.fd, 0, os.SEEK_SET)
            return read_fd(self.fd, os.fstat(self.fd).st_size)

    def commit(self, expect: Snapshot | None = None) -> None:
        """Replace the target with the temporary file, durably; ``expect`` as for ``write_atomic``."""
        with self._guarded():
            check_writable(self.target)
            try:
                _settle(self.fd, self.mode, self.owner)
            finally:
                self._close()
            if expect is not None:
                _check_unchanged(self.name, self.target, expect)
            assert self.temporary is not None  # removed only by discard, after which nothing is committed
            os.replace(self.temporary, self.target)
            self.temporary = None
        _fsync_directory(self.directory)

    def discard(self) -> None:
        """Remove the temporary file (nothing when it was committed or removed already)."""
        self._close()
        if self.temporary is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.temporary)
            self.temporary = None

    def _close(self) -> None:
        if self.open:
            self.open = False
            os.close(self.fd)

    @contextlib.contextmanager
    def _guarded(self) -> Iterator[None]:
        """A failure removes the temporary file; an ``OSError`` becomes a ``WriteError`` naming the file."""
        try:
            yield
        except BaseException as error:
            self.discard()
            if isinstance(error, OSError) and not isinstance(error, WriteError):
                raise _failed(self.name, error) from error
            raise


def write_atomic(
    path: str | os.PathLike,
    data: bytes,
    *,
    expect: Snapshot | None = None,
    mode: int | None = None,
) -> None:
    """Replace the regular file ``path`` (or create it) with ``data`` atomically.

    ``expect`` is the ``snapshot`` taken when the file was read: if the file
    has since vanished or changed, nothing is written. ``mode``, owner and group
    default to the existing file's (a new file gets the umask's mode). A
    symbolic link is followed: its target is replaced, the link stays.
    """
    staged = Staged(path, mode=mode)
    staged.write((data,))
    staged.commit(expect)


def write_output(path: str | os.PathLike, data: bytes | Iterable[bytes]) -> None:
    """Write ``data`` (bytes, or pieces of them written as they come, never joined) to ``path`` named by the
    user (``-o``): a FIFO or character device directly, a file atomically (a temporary file beside it,
    renamed once every piece is in; a failure leaves the file as it was)."""
    name = os.fspath(path)
    pieces: Iterable[bytes] = (data,) if isinstance(data, bytes) else data
    try:
        info = os.stat(name)
    except OSError:
        info = None
    if info is None or stat.S_ISREG(info.st_mode):
        _write_staged(name, pieces)
    elif stat.S_ISFIFO(info.st_mode) or stat.S_ISCHR(info.st_mode):
        _write_stream(name, pieces)
    else:
        raise _error(f"{name} is {kind_of(info.st_mode)}, not a regular file; not written", "not a regular file")


def _write_staged(name: str, pieces: Iterable[bytes]) -> None:
    staged = Staged(name)
    staged.write(pieces)
    staged.commit()


def _write_stream(name: str, pieces: Iterable[bytes]) -> None:
    """Write to a FIFO or a device as a shell redirection would, without creating or truncating anything.

    What was opened is asked again (``fstat``) before anything is written: a regular file swapped in
    since ``write_output`` looked is replaced atomically instead, never overwritten in place; anything
    else is refused.
    """
    try:
        fd = os.open(name, os.O_WRONLY | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as error:
        raise _not_written(name, error) from error
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISFIFO(mode) or stat.S_ISCHR(mode):
            for piece in pieces:
                view = memoryview(piece)
                while view:
                    view = view[os.write(fd, view) :]
            return
    except OSError as error:
        raise _not_written(name, error) from error
    finally:
        os.close(fd)
    if not stat.S_ISREG(mode):
        raise _error(f"{name} is {kind_of(mode)}, not a regular file; not written", "not a regular file")
    _write_staged(name, pieces)


def _not_written(name: str, error: OSError) -> WriteError:
    reason = error.strerror or str(error)
    return _error(f"{name} was not written: {reason}", reason)


def _create_new(name: str, data: bytes, mode: int, owner: os.stat_result | None) -> None:
    """Create ``name`` holding ``data`` (``FileExistsError`` when anything is there); a failure removes it.

    ``O_CREAT | O_EXCL`` never follows a symbolic link, dangling or not, and
    never replaces a file, so the new bytes cannot reach through a link or over
    another file.
    """
    fd = os.open(name, CREATE, 0o600)
    try:
        try:
            _fill(fd, data, mode, owner)
        finally:
            os.close(fd)
    except BaseException:
        try:
            os.unlink(name)
        except OSError:
            pass
        raise
    _fsync_directory(os.path.dirname(os.path.abspath(name)))


def write_new(path: str | os.PathLike, data: bytes, *, mode: int | None = None) -> None:
    """Create ``path`` holding ``data``; refuse when anything exists there."""
    name = os.fspath(path)
    try:
        _create_new(name, data, _default_mode() if mode is None else mode, None)
    except FileExistsError:
        raise _error(f"{name} already exists; not overwritten. Remove it, or write elsewhere with -o FILE") from None
    except OSError as error:
        reason = error.strerror or str(error)
        raise _error(f"{name} was not written: {reason}", reason) from error


def write_backup(path: str | os.PathLike, data: bytes, original: os.stat_result) -> str:
    """Keep ``data`` as ``PATH.orig`` (then ``.orig.1`` …) with the owner and mode of ``original``; its name."""
    name = os.fspath(path)
    for number in range(MAX_BACKUPS):
        backup = f"{name}.orig" if number == 0 else f"{name}.orig.{number}"
        try:
            _create_new(backup, data, stat.S_IMODE(original.st_mode), original)
        except FileExistsError:
            continue
        except OSError as error:
            reason = error.strerror or str(error)
            raise _error(f"{name} was not fixed: its backup {backup} could not be written: {reason}", reason) from error
        return backup
    raise _error(
        f"{name} was not fixed: {name}.orig and {MAX_BACKUPS - 1} numbered backups exist; remove some",
        "too many backups",
    )

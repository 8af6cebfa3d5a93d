"""Inputs that are not plain files: archive members, and files behind fsspec URLs.

Archives: the ``.ava`` members of ``.zip``, ``.tar``, ``.tar.gz`` and ``.tar.xz`` files.

A member is named ``assets.zip!models/robot.ava`` in every output and read with
the standard library, never extracted to disk. What a member holds is measured
while it is read, never trusted from its header: past ``max-archive-member``
bytes (default 256 MiB) it is AVA100 "member too large", so a zip bomb ends as a
finding. A member whose name climbs out (``../``, an absolute name) and a link
member are reported by name (AVA100) and never followed.

URLs (``s3://``, ``gs://``, ``memory://``, ``file://``, any file system fsspec
knows; the optional extra ``avalint[remote]``): a file is checked as named, a
directory walked one directory at a time (fsspec's ``walk``, in name order) for
its ``.ava`` files, each named by its URL.
"""

from __future__ import annotations

import errno
import io
import os
import stat
import tarfile
import zipfile
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import IO, Any, BinaryIO

from avalint.workspace.discovery import SUFFIX, Source

MAX_ARCHIVE_MEMBER = 256 * 1024 * 1024  # bytes, unless `max-archive-member` says otherwise
CHUNK = 1024 * 1024
SEPARATOR = "!"
try:
    from lzma import LZMAError
except ImportError:  # a Python without lzma reads no .tar.xz at all
    LZMAError = zlib.error  # type: ignore[misc,assignment]
# What a damaged compressed archive raises besides tarfile's and zipfile's own errors.
DECOMPRESSION_ERRORS = (zlib.error, LZMAError)


Identity = tuple[int, int, int]  # an archive's inode, size and mtime: it is still the one listed


@dataclass(frozen=True)
class Member:
    """Where an archive member's bytes are: the archive on disk and the member's name in it."""

    archive: str
    name: str
    # In an uncompressed tar: (the archive's identity when listed, where the bytes start, how many), so
    # that a worker reads them at once instead of scanning every header of the archive first.
    span: tuple[Identity, int, int] | None = None


@dataclass(frozen=True)
class Remote:
    """A file behind an fsspec URL."""

    url: str


def remote_sources(url: str) -> Iterator[Source]:
    """The file at ``url``, or the ``.ava`` files under it, each named by its URL, as the listing finds
    them: one directory listed at a time, so that checking starts before the listing ends."""
    try:
        import fsspec
    except ImportError:
        yield Source(url, url, _problem("URLs need fsspec: pip install 'avalint[remote]'"))
        return
    try:
        fs, root = fsspec.core.url_to_fs(url)
        if not fs.isdir(root):  # a file, or nothing there: reading it says which
            yield Source(url, url, member=Remote(url))
            return
        for directory, subdirectories, files in fs.walk(root):
            subdirectories.sort()  # walked in name order, as a local directory is
            for name in sorted(files):
                if name.lower().endswith(SUFFIX):
                    shown = fs.unstrip_protocol(f"{directory.rstrip('/')}/{name}")
                    yield Source(shown, shown, member=Remote(shown))
    except (OSError, ValueError, ImportError) as error:
        yield Source(url, url, _problem(f"cannot list it: {error}"))


def _problem(text: str) -> OSError:
    return OSError(errno.EINVAL, text)


def _unsafe(name: str) -> bool:
    """A member name that climbs out (``..``) or is absolute (``/``, ``C:``), ``\\`` read as ``/``: what
    ``PurePosixPath`` says of it, without making one for each of an archive's members."""
    posix = name.replace("\\", "/")
    return posix.startswith("/") or ".." in posix.split("/") or (len(name) > 1 and name[1] == ":")


def members(archive: str, display: str) -> list[Source]:
    """One ``Source`` per ``.ava`` member, in the archive's order; an unreadable archive is one source."""
    return list(iter_members(archive, display))


def iter_members(archive: str, display: str) -> Iterator[Source]:
    """``members`` as the archive's listing finds them, so that checking starts before a long listing
    ends (a tar's headers are read one after another). An archive that cannot be opened or listed is
    one source; one damaged further on ends with it, after the members listed before the damage."""
    try:
        entries = _zip_entries(archive) if archive.lower().endswith(".zip") else _tar_entries(archive)
        for name, link, span in entries:
            if not name.lower().endswith(SUFFIX):
                continue
            shown = f"{display}{SEPARATOR}{name}"
            refused: OSError | None = None
            if link:
                refused = _problem("a link member, not followed")
            elif _unsafe(name):
                refused = _problem("a member named outside the archive, not followed")
            yield Source(shown, archive, refused, member=Member(archive, name, span))
    except (OSError, zipfile.BadZipFile, tarfile.TarError, EOFError, ValueError, *DECOMPRESSION_ERRORS) as error:
        reason = getattr(error, "strerror", None) or str(error) or type(error).__name__
        yield Source(display, archive, _problem(f"not a readable archive: {reason}"))


Entry = tuple[str, bool, tuple[Identity, int, int] | None]  # name, a link?, Member.span


def _zip_entries(archive: str) -> list[Entry]:
    with _open_archive(archive)[0] as stream, zipfile.ZipFile(stream) as opened:
        return [
            (info.filename, stat.S_ISLNK(info.external_attr >> 16), None)
            for info in opened.infolist()
            if not info.is_dir()
        ]


def _tar_entries(archive: str) -> Iterator[Entry]:
    """The tar's entries as its headers are read (each once: not a list of them all first)."""
    stream, identity = _open_archive(archive)
    with stream, tarfile.open(fileobj=stream) as opened:
        plain = opened.fileobj is stream  # not decompressed: its bytes lie in place
        for info in opened:
            if not info.isdir():
                yield (info.name, info.issym() or info.islnk(),
                       (identity, info.offset_data, info.size) if plain and info.isreg() else None)


def _open_archive(archive: str) -> tuple[BinaryIO, Identity]:
    """The archive (or a local file named by URL) opened once, as a regular file (``reading.open_regular``:
    a FIFO or a device swapped in since it was named is refused, never opened for reading or waited on),
    and its identity."""
    from avalint.core.reading import open_regular

    fd, info = open_regular(archive)
    return os.fdopen(fd, "rb"), (info.st_ino, info.st_size, info.st_mtime_ns)


def read_member(member: Member | Remote, limit: int = MAX_ARCHIVE_MEMBER) -> bytes:
    """A member's bytes, at most ``limit`` of them (counted as read); ``OSError`` otherwise."""
    try:
        with _open_member(member, limit) as stream:
            data = bytearray()
            while len(data) <= limit:
                chunk = stream.read(min(CHUNK, limit + 1 - len(data)))
                if not chunk:
                    return bytes(data)
                data += chunk
    except FileNotFoundError as error:
        raise _problem(f"no such file: {error}") from None
    except (zipfile.BadZipFile, tarfile.TarError, EOFError, ValueError, KeyError, RuntimeError,
            *DECOMPRESSION_ERRORS) as error:
        raise _problem(f"it could not be read: {error}") from None
    raise _problem(f"member too large (over {limit} bytes, max-archive-member)")


def _open_member(member: Member | Remote, limit: int) -> IO[bytes]:
    if isinstance(member, Remote):
        return _open_remote(member.url)
    stream, identity = _open_archive(member.archive)
    if member.span is not None and member.span[0] == identity:
        with stream:
            return _span(stream, *member.span[1:], limit)
    if member.archive.lower().endswith(".zip"):
        return _opened(member.archive, stream, identity, zipfile.ZipFile).open(member.name)
    opened, index = _opened(member.archive, stream, identity, _indexed_tar)
    found = opened.extractfile(index[member.name])
    if found is None:
        raise _problem("not a regular member")
    return found


def _open_remote(url: str) -> IO[bytes]:
    """The file behind ``url``; a local one (``file://``) opened as a named path is, as a regular file."""
    import fsspec
    from fsspec.implementations.local import LocalFileSystem

    fs, path = fsspec.core.url_to_fs(url)
    if isinstance(fs, LocalFileSystem):  # a FIFO or a device is refused, never waited on or read
        return _open_archive(path)[0]
    return fs.open(path, "rb")  # the file system found once, not a second time through fsspec.open


def _span(stream: BinaryIO, start: int, size: int, limit: int) -> io.BytesIO:
    """``size`` bytes of the archive from ``start`` (no more than ``limit`` + 1 of them are read)."""
    wanted = min(size, limit + 1)
    parts, done = [], 0
    while done < wanted:
        part = os.pread(stream.fileno(), min(wanted - done, CHUNK * 64), start + done)
        if not part:
            raise _problem("it could not be read: the archive ends inside it")
        parts.append(part)
        done += len(part)
    return io.BytesIO(b"".join(parts))


def _indexed_tar(stream: BinaryIO) -> tuple[tarfile.TarFile, dict[str, tarfile.TarInfo]]:
    """The open archive and its members by name (the last of a name, as ``getmember``): ``getmember``
    itself scans every member, once per member read."""
    opened = tarfile.open(fileobj=stream)
    return opened, {info.name: info for info in opened.getmembers()}


# One archive open at a time per process (while it stays the same file): members are read in the
# archive's order, so a compressed tar is decompressed once, not once per member.
_current: dict[tuple[str, Identity, Callable[[BinaryIO], Any]], tuple[BinaryIO, Any]] = {}


def _opened(archive: str, stream: BinaryIO, identity: Identity, opener: Callable[[BinaryIO], Any]) -> Any:
    """``opener`` of the archive ``stream`` holds, or of the same archive opened before (``stream`` closed)."""
    key = (archive, identity, opener)
    if key in _current:
        stream.close()
        return _current[key][1]
    try:
        opened = opener(stream)
    except BaseException:
        stream.close()
        raise
    for kept, _ in _current.values():
        kept.close()
    _current.clear()
    _current[key] = (stream, opened)
    return opened

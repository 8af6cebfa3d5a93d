"""The ``.ava`` members of ``.zip``, ``.tar``, ``.tar.gz`` and ``.tar.xz`` files: one iterator that
lists them, and reading one member, both bounded where the archive's bytes enter.

A member is named ``assets.zip!models/robot.ava`` in every output and read with
the standard library, never extracted to disk. Every member is checked, in the
archive's order, each known by where it lies (not by its name): a name the
archive holds more than once is checked each time, the later ones shown as
``NAME~2``, ``NAME~3``…, and the run is told which one extraction keeps (the
last). What is bounded:

- a member: past ``max-archive-member`` bytes (default 256 MiB, counted as read,
  never trusted from its header) it is AVA100 "member too large";
- an archive: a compressed tar is never decompressed past ``max-archive-bytes``
  (default 1 GiB, counted as its stream is read, while it is listed and while a
  member is read), nor a zip's ``.ava`` members read past that many bytes in all
  (zipfile never yields more of a member than its directory declares, so the
  declared sizes bound it); past it the archive is AVA100 after the members before;
- a zip whose entries overlap (two entries sharing compressed bytes, or an entry
  running into the next one or the central directory: the overlapping-entry zip
  bomb) is AVA100 as a whole, none of its members read;
- a GNU sparse member (its stored bytes are not its contents), a link member and
  a member named outside the archive (``../``, an absolute name) are AVA100 by
  name, never followed.

A process reading members keeps the archive open between reads: members read in
the archive's order decompress a compressed tar once.
"""

from __future__ import annotations

import bz2
import errno
import gzip
import io
import itertools
import lzma
import os
import stat
import struct
import tarfile
import zipfile
import zlib
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import IO, Any, BinaryIO

from avalint.core.reading import open_regular
from avalint.workspace.inputs import SUFFIX, Source, problem

MAX_ARCHIVE_MEMBER = 256 * 1024 * 1024  # bytes, unless `max-archive-member` says otherwise
MAX_ARCHIVE_BYTES = 1024 * 1024 * 1024  # bytes decompressed per archive, unless `max-archive-bytes` says otherwise
CHUNK = 1024 * 1024
SEPARATOR = "!"
LOCAL_HEADER = 30  # a zip local header's fixed part; its name and extra field lengths are its last 4 bytes
# What a damaged archive raises besides OSError.
ARCHIVE_ERRORS = (zipfile.BadZipFile, tarfile.TarError, EOFError, ValueError, zlib.error, lzma.LZMAError)

Identity = tuple[int, int, int]  # an archive's inode, size and mtime: it is still the one listed


@dataclass(frozen=True)
class Member:
    """Where an archive member's bytes are: the archive on disk, the member's name and where it lies
    (``at``: a zip entry's local header offset, a tar header's offset in the tar stream)."""

    archive: str
    name: str
    at: int = -1
    # In an uncompressed tar: (the archive's identity when listed, where the bytes start, how many), so
    # that a worker reads them at once instead of scanning every header of the archive first.
    span: tuple[Identity, int, int] | None = None
    budget: int = MAX_ARCHIVE_BYTES  # bytes the archive may decompress to reach and read it


@dataclass(frozen=True)
class Entry:
    """One entry of an archive's listing."""

    name: str
    at: int
    size: int  # declared
    refused: str | None = None  # why it is not read (a link, a sparse member)
    span: tuple[Identity, int, int] | None = None


class Over(OSError):
    """An archive that would decompress past its byte budget."""


def _over(text: str) -> Over:
    return Over(errno.EINVAL, text)


class Counted:
    """A (decompressed) stream read in chunks, its position never past ``budget`` (None: no budget).
    Reading in chunks also keeps a header that claims a huge size from sizing an allocation."""

    def __init__(self, inner: IO[bytes], budget: int | None) -> None:
        self.inner, self.budget, self.position = inner, budget, 0

    def read(self, size: int | None = -1) -> bytes:
        parts: list[bytes] = []
        left = None if size is None or size < 0 else size
        while left is None or left > 0:
            part = self.inner.read(CHUNK if left is None else min(CHUNK, left))
            if not part:
                break
            self.position += len(part)
            if self.budget is not None and self.position > self.budget:
                raise _over(f"more than {self.budget} bytes decompressed (max-archive-bytes)")
            parts.append(part)
            left = None if left is None else left - len(part)
        return b"".join(parts)

    def seek(self, offset: int, whence: int = os.SEEK_SET) -> int:
        target = offset if whence == os.SEEK_SET else self.position + offset
        if whence not in (os.SEEK_SET, os.SEEK_CUR) or target < self.position:
            self.position = self.inner.seek(offset if whence == os.SEEK_SET else target)  # a rewind: a new pass
            return self.position
        while self.position < target and self.read(min(CHUNK, target - self.position)):
            pass
        return self.position

    def tell(self) -> int:
        return self.position

    def seekable(self) -> bool:
        return True

    def close(self) -> None:
        self.inner.close()


def open_archive(archive: str) -> tuple[BinaryIO, Identity]:
    """The archive opened once, as a regular file (a FIFO or a device swapped in since it was named is
    refused, never opened for reading or waited on), and its identity."""
    fd, info = open_regular(archive)
    return os.fdopen(fd, "rb"), (info.st_ino, info.st_size, info.st_mtime_ns)


def _decompressed(raw: BinaryIO, budget: int) -> tuple[Counted, bool]:
    """The tar stream the archive holds, counted (budgeted when it is compressed), and whether it is."""
    head = os.pread(raw.fileno(), 6, 0)
    inner: Any
    if head.startswith(b"\x1f\x8b"):
        inner = gzip.GzipFile(fileobj=raw, mode="rb")
    elif head.startswith(b"\xfd7zXZ\x00"):
        inner = lzma.LZMAFile(raw)
    elif head.startswith(b"BZh"):
        inner = bz2.BZ2File(raw)
    else:
        return Counted(raw, None), False
    return Counted(inner, budget), True


class _Tar:
    """One pass over a tar's stream: its headers read in order, each once."""

    listing = False  # the pass a listing reads headers with (members read in this process read on from it)

    def __init__(self, archive: str, budget: int) -> None:
        self.raw, self.identity = open_archive(archive)
        PASSES[archive] += 1
        try:
            self.stream, self.compressed = _decompressed(self.raw, budget)
            self.opened = tarfile.open(fileobj=self.stream, mode="r:")  # type: ignore[call-overload]
        except BaseException:
            self.raw.close()
            raise
        self.met: dict[int, tarfile.TarInfo] = {}  # header offset -> header, as read

    def next(self) -> tarfile.TarInfo | None:
        info = self.opened.next()
        if info is not None:
            self.met[info.offset] = info
        return info

    def close(self) -> None:
        self.opened.close()
        self.stream.close()
        self.raw.close()


def _tar_entries(archive: str, budget: int) -> Iterator[Entry]:
    """The tar's entries as its headers are read (each once: not a list of them all first)."""
    tar = _Tar(archive, budget)
    tar.listing = True
    key = (archive, tar.identity, os.getpid())
    _current[key] = tar  # a member read in this process reads on from this pass
    try:
        while (info := tar.next()) is not None:
            if not info.isdir():
                yield _tar_entry(info, tar)
    finally:
        if _current.get(key) is tar:
            del _current[key]
        tar.close()


def _tar_entry(info: tarfile.TarInfo, tar: _Tar) -> Entry:
    refused = None
    if info.issym() or info.islnk():
        refused = "a link member, not followed"
    elif info.issparse():
        refused = "a GNU sparse member (its stored bytes are not its contents), not read: extract it to check it"
    elif not info.isreg():
        refused = "not a regular member"
    plain = not tar.compressed and refused is None
    span = (tar.identity, info.offset_data, info.size) if plain else None
    return Entry(info.name, info.offset, info.size, refused, span)


def _zip_entries(archive: str) -> list[Entry]:
    stream, _ = open_archive(archive)
    with stream, zipfile.ZipFile(stream) as opened:
        infos = opened.infolist()
        overlap = _overlap(stream, infos, opened.start_dir)
        if overlap:
            raise problem(overlap)
        return [
            Entry(info.filename, info.header_offset, info.file_size,
                  "a link member, not followed" if stat.S_ISLNK(info.external_attr >> 16) else None)
            for info in infos if not info.is_dir()
        ]


def _overlap(stream: BinaryIO, infos: list[zipfile.ZipInfo], directory: int) -> str | None:
    """Why the entries' bytes overlap (each entry's local header, name, extra field and compressed data,
    from where the central directory says it starts), or None."""
    spans = []
    for info in infos:
        header = os.pread(stream.fileno(), LOCAL_HEADER, info.header_offset)
        names = struct.unpack("<HH", header[26:30]) if len(header) == LOCAL_HEADER else (0, 0)
        spans.append((info.header_offset, info.header_offset + LOCAL_HEADER + sum(names) + info.compress_size,
                      info.filename))
    spans.sort()
    for (_, end, name), (start, _, other) in itertools.pairwise(spans):
        if start < end:
            return f"entries {name!r} and {other!r} overlap (a zip bomb?); no member read"
    if spans and spans[-1][1] > directory:
        return f"entry {spans[-1][2]!r} runs into the central directory (a zip bomb?); no member read"
    return None


def _unsafe(name: str) -> bool:
    """A member name that climbs out (``..``) or is absolute (``/``, ``C:``), ``\\`` read as ``/``: what
    ``PurePosixPath`` says of it, without making one for each of an archive's members."""
    posix = name.replace("\\", "/")
    return posix.startswith("/") or ".." in posix.split("/") or (len(name) > 1 and name[1] == ":")


Notice = Callable[[str], None]


def _refusal(entry: Entry) -> str | None:
    """Why a ``.ava`` entry is reported by name and not read, or None."""
    if entry.refused is None and _unsafe(entry.name):
        return "a member named outside the archive, not followed"
    return entry.refused


def iter_members(archive: str, display: str, budget: int = MAX_ARCHIVE_BYTES,
                 notice: Notice | None = None) -> Iterator[Source]:
    """One ``Source`` per ``.ava`` member, in the archive's order, as its listing finds them, so that
    checking starts before a long listing ends. An archive that cannot be opened or listed is one
    source; one damaged (or over its budget) further on ends with it, after the members before."""
    seen: Counter[str] = Counter()
    declared = 0  # a zip's: its members' declared sizes bound what reading them decompresses
    zipped = archive.lower().endswith(".zip")
    try:
        for entry in _zip_entries(archive) if zipped else _tar_entries(archive, budget):
            if not entry.name.lower().endswith(SUFFIX):
                continue
            refused = _refusal(entry)
            declared += entry.size if refused is None and zipped else 0
            if declared > budget:
                raise _over(f"its .ava members hold more than {budget} bytes (max-archive-bytes): "
                           f"{entry.name} and the members after it not read")
            seen[entry.name] += 1
            shown = f"{display}{SEPARATOR}{entry.name}" + (f"~{seen[entry.name]}" if seen[entry.name] > 1 else "")
            yield Source(shown, archive, None if refused is None else problem(refused),
                         member=Member(archive, entry.name, entry.at, entry.span, budget))
    except Over as error:
        yield Source(display, archive, problem(f"{error.strerror}; the rest of the archive is not read"))
    except (OSError, *ARCHIVE_ERRORS) as error:
        reason = getattr(error, "strerror", None) or str(error) or type(error).__name__
        yield Source(display, archive, problem(f"not a readable archive: {reason}"))
    if notice is not None:
        _tell_duplicates(display, seen, notice)


def _tell_duplicates(display: str, seen: Counter[str], notice: Notice) -> None:
    repeated = [(name, count) for name, count in seen.items() if count > 1]
    if repeated:
        examples = ", ".join(f"{name} {count} times" for name, count in repeated[:3])
        more = f" and {len(repeated) - 3} more" if len(repeated) > 3 else ""
        notice(f"{display} holds {len(repeated)} member name(s) more than once ({examples}{more}): each is "
               f"checked, the later ones shown as NAME~2, NAME~3…; extraction keeps the last of each")


def read_archive_member(member: Member, limit: int) -> IO[bytes]:
    """The member's bytes as a stream (no more than ``limit`` + 1 of them read when it lies in place)."""
    if member.archive.lower().endswith(".zip"):
        return _zip_member(member)
    if member.span is not None:
        stream, identity = open_archive(member.archive)
        with stream:
            if member.span[0] == identity:
                return _span(stream, *member.span[1:], limit)
    return _tar_member(member)


def _span(stream: BinaryIO, start: int, size: int, limit: int) -> IO[bytes]:
    """``size`` bytes of the archive from ``start`` (no more than ``limit`` + 1 of them are read)."""
    wanted = min(size, limit + 1)
    parts, done = [], 0
    while done < wanted:
        part = os.pread(stream.fileno(), min(wanted - done, CHUNK * 64), start + done)
        if not part:
            raise problem("it could not be read: the archive ends inside it")
        parts.append(part)
        done += len(part)
    return io.BytesIO(b"".join(parts))


# One archive open at a time per process (while it stays the same file): members are read in the
# archive's order, so a compressed tar is decompressed once, not once per member.
# Kept by process: a worker forked while a listing is under way must not read on from its descriptor
# (the file offset is the listing's too).
_current: dict[tuple[str, Identity, int], Any] = {}
PASSES: Counter[str] = Counter()  # passes over each tar's stream this process began (its headers from the first)


def _kept(member: Member, opener: Callable[[str, int], Any], fresh: Callable[[Any, int], bool]) -> Any:
    """The archive open in this process (``opener`` of it), a new pass when ``fresh`` says the one kept
    cannot reach the member any more or the file changed."""
    identity = _identity(member.archive)
    key = (member.archive, identity, os.getpid())
    kept = _current.get(key)
    if kept is not None and not fresh(kept, member.at):
        return kept
    for (_, _, pid), old in _current.items():
        if pid == key[2] and not old.listing:  # a listing still under way closes its own pass when it ends
            old.close()
    _current.clear()
    opened = opener(member.archive, member.budget)
    _current[key] = opened
    return opened


def _identity(archive: str) -> Identity:
    info = os.stat(archive)
    return (info.st_ino, info.st_size, info.st_mtime_ns)


class _Zip:
    listing = False

    def __init__(self, archive: str, budget: int) -> None:
        self.raw, _ = open_archive(archive)
        try:
            self.opened = zipfile.ZipFile(self.raw)
        except BaseException:
            self.raw.close()
            raise
        self.by_offset = {info.header_offset: info for info in self.opened.infolist()}

    def close(self) -> None:
        self.opened.close()
        self.raw.close()


def _zip_member(member: Member) -> IO[bytes]:
    opened: _Zip = _kept(member, _Zip, lambda kept, at: False)
    info = opened.by_offset.get(member.at)
    if info is None or info.filename != member.name:
        raise problem("the archive changed since it was listed")
    return opened.opened.open(info)


def _behind(tar: _Tar, at: int) -> bool:
    """Whether the member whose header is at ``at`` lies behind the pass ``tar`` (read it in a new one)."""
    info = tar.met.get(at)
    return info.offset_data < tar.stream.position if info is not None else at < tar.opened.offset


def _tar_member(member: Member) -> IO[bytes]:
    """The member read on from the pass kept open (a new pass only when it lies behind it)."""
    tar: _Tar = _kept(member, _Tar, _behind)
    info = tar.met.get(member.at)
    while info is None:
        info = tar.next()
        if info is None or info.offset > member.at:
            raise problem("the archive changed since it was listed")
        if info.offset != member.at:
            info = None
    if info.name != member.name:
        raise problem("the archive changed since it was listed")
    found = tar.opened.extractfile(info)
    if found is None:
        raise problem("not a regular member")
    return found

"""Inputs that are not plain files: archive members (``avalint.workspace.archives``), and files behind
fsspec URLs; reading either.

URLs (``s3://``, ``gs://``, ``memory://``, ``file://``, chained ones such as
``zip://::file:///srv/a.zip``, any file system fsspec knows; the optional extra
``avalint[remote]``, ``avalint[s3]`` for S3): a file is checked as named, a
directory walked one directory at a time (in name order) for its ``.ava`` files,
each named by its URL, the chain after the first ``::`` kept. A ``file://``
directory is walked as a directory on disk is (``walking.walk_tree``: the same
link policy); another file system's links are kept only when they say where
they lead and that lies inside the walked prefix. A URL whose file system needs
a package that is not installed is ``MissingPackage``: avalint cannot do its job
(exit 2), never a finding.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from avalint.core.errors import ConfigError
from avalint.workspace.archives import (
    ARCHIVE_ERRORS,
    CHUNK,
    MAX_ARCHIVE_MEMBER,
    Member,
    iter_members,
    open_archive,
    read_archive_member,
)
from avalint.workspace.inputs import SUFFIX, Source, problem
from avalint.workspace.walking import remote_link_kept, walk_tree

__all__ = ["MAX_ARCHIVE_MEMBER", "Member", "MissingPackage", "Remote", "iter_members", "read_member", "remote_sources"]

REMOTE = "pip install 'avalint[remote]'"
# The extras that bring a file system's package, by protocol (other protocols name the package itself).
EXTRAS = {"s3": "s3", "s3a": "s3"}


class MissingPackage(ConfigError):
    """An input needs an optional package that is not installed: one line naming what to install."""


@dataclass(frozen=True)
class Remote:
    """A file behind an fsspec URL."""

    url: str


def _file_system(url: str):  # -> (fsspec file system, path)
    """The file system and path of ``url``; ``MissingPackage`` naming the extra when its package is missing."""
    try:
        # Imported here for start-up time: only this path needs it.
        import fsspec
    except ImportError:
        raise MissingPackage(f"{url}: URLs need fsspec: {REMOTE}") from None
    try:
        return fsspec.core.url_to_fs(url)
    except ImportError as error:
        protocol = url.split("://", 1)[0].split("::")[-1].lower()
        package = getattr(error.__cause__, "name", None) or error.name  # fsspec names it in the error it chains
        if protocol in EXTRAS:
            raise MissingPackage(f"{url}: {protocol}:// URLs need {package or 'their package'}: "
                                 f"pip install 'avalint[{EXTRAS[protocol]}]'") from None
        if package:
            raise MissingPackage(f"{url}: {protocol}:// URLs need {package}: pip install {package}") from None
        raise MissingPackage(f"{url}: {error}") from None


def remote_sources(url: str) -> Iterator[Source]:
    """The file at ``url``, or the ``.ava`` files under it, each named by its URL, as the listing finds
    them: one directory listed at a time, so that checking starts before the listing ends."""
    fs, root = _file_system(url)
    chain = url.split("::", 1)[1] if "::" in url else None

    def named(path: str) -> str:
        shown = fs.unstrip_protocol(path)
        return shown if chain is None else f"{shown}::{chain}"

    try:
        if _is_local(fs) and chain is None:
            yield from _local(fs, root, url)
            return
        if not fs.isdir(root):  # a file, or nothing there: reading it says which
            yield Source(url, url, member=Remote(url))
            return
        yield from _walked(fs, root, named)
    except (OSError, ValueError) as error:
        yield Source(url, url, problem(f"cannot list it: {error}"))


def _is_local(fs) -> bool:
    # Imported here for start-up time: only this path needs it.
    from fsspec.implementations.local import LocalFileSystem

    return isinstance(fs, LocalFileSystem)


def _local(fs, root: str, url: str) -> Iterator[Source]:
    """A ``file://`` URL: the file, or the directory walked as on disk (its link policy), named by URL."""
    if not os.path.isdir(root):
        yield Source(url, url, member=Remote(url))
        return
    yield from walk_tree(root, lambda directory: ((), Path(root)), shown=fs.unstrip_protocol)


def _walked(fs, root: str, named) -> Iterator[Source]:
    """The ``.ava`` files under ``root`` in name order, directories and links that lead out of ``root``
    left out (what the file system reports of them)."""
    for directory, subdirectories, files in fs.walk(root, detail=True):
        for name in sorted(subdirectories):
            if subdirectories[name].get("islink") or subdirectories[name].get("type") == "link":
                del subdirectories[name]  # a directory link is never followed
        ordered = dict(sorted(subdirectories.items()))
        subdirectories.clear()
        subdirectories.update(ordered)  # walked in name order, as a local directory is
        for name in sorted(files):
            if name.lower().endswith(SUFFIX) and remote_link_kept(directory, files[name], root):
                shown = named(f"{directory.rstrip('/')}/{name}" if directory.rstrip("/") else name)
                yield Source(shown, shown, member=Remote(shown))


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
        raise problem(f"no such file: {error}") from None
    except OSError as error:
        if error.strerror:
            raise
        raise problem(f"it could not be read: {error}") from None
    except (*ARCHIVE_ERRORS, KeyError, RuntimeError) as error:
        raise problem(f"it could not be read: {error}") from None
    raise problem(f"member too large (over {limit} bytes, max-archive-member)")


@contextmanager
def _open_member(member: Member | Remote, limit: int) -> Iterator[IO[bytes]]:
    if isinstance(member, Member):
        with read_archive_member(member, limit) as stream:
            yield stream
        return
    fs, path = _file_system(member.url)  # held while the file is read: a zip:// file system closes its archive
    if _is_local(fs):  # a FIFO or a device is refused, never waited on or read
        with open_archive(path)[0] as stream:
            yield stream
    else:
        with fs.open(path, "rb") as stream:  # the file system found once, not a second time through fsspec.open
            yield stream

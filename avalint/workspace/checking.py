"""One file checked: read (a file on disk, an archive member, bytes already read), decoded, the
selected rules run, one ``FileReport``. What a worker process, a Dask worker and this process run
for each file (``avalint.workspace.pipeline`` runs many)."""

from __future__ import annotations

import sys
from time import perf_counter

# Modules, their functions looked up at each call (as a test may replace one to watch it).
from avalint.analysis import engine
from avalint.analysis.engine import Contents, unreadable
from avalint.core import reading
from avalint.reporting import reporters
from avalint.reporting.reporters import FileReport
from avalint.workspace import sources


def check_data(data, display: str, path: str | None, settings, excerpts: bool, cache=None, hashed: bool = False):
    """The ``FileReport`` of bytes already read (through ``cache``, an ``avalint.workspace.cache.Cache``, if given).

    ``data`` is ``bytes`` (standard input, kept for the excerpts) or an
    ``engine.Contents`` of the file at ``path``, let go once decoded so a large
    file is not held twice while the rules run. Its excerpts are then read
    again, and dumped only when those bytes hash as the checked ones did: a
    dump never shows bytes other than those its findings are about. The
    SHA-256 of the bytes checked (with ``excerpts`` or ``hashed``: the formats
    that read the file again or give its hash) is the report's ``sha256``;
    whatever reads the file again later compares with it.
    """
    started = perf_counter()
    size = data.size if isinstance(data, Contents) else len(data)
    # Before the check, which takes the bytes; a cache hit's bytes are those its key was made of.
    sha256 = reading.sha256_of(data.peek() if isinstance(data, Contents) else data) if excerpts or hashed else None
    diagnostics = (
        cache.check(data, settings, display) if cache is not None else engine.check_bytes(data, settings, display)
    )
    report = FileReport(display, path, size, diagnostics, sha256=sha256,
                        omitted=getattr(diagnostics, "omitted", ()), seconds=perf_counter() - started)
    if excerpts and diagnostics and sha256 is not None:
        if isinstance(data, Contents):
            # A cache hit leaves the bytes in place; a check took them.
            data = data.peek() if data.held else reading.read_again(path, size, sha256) if path is not None else None
        if data is None:
            report.changed = True
        else:
            report.excerpts = reporters.excerpts_for(diagnostics, data)
    return report


def read_input(source, max_archive_member: int) -> bytes:
    """The bytes of one input (a file on disk, an archive member read into memory and never extracted,
    standard input); ``OSError`` when it cannot be read, the error discovery met included."""
    if source.error is not None:
        raise source.error
    if source.is_stdin:
        return sys.stdin.buffer.read()
    if source.member is not None:
        return sources.read_member(source.member, max_archive_member)
    return reading.read_regular(source.path, tree=source.tree)[0]


def check_source(source, settings, excerpts: bool = False, cache=None, hashed: bool = False):
    """Read and check one input; an unreadable one is AVA100 (when selected), not an exception. A file on
    disk is let go once decoded (``Contents``); an archive member's size is counted as read."""
    try:
        data = read_input(source, settings.options.max_archive_member)
    except OSError as error:
        path = None if source.member is not None else source.path
        return FileReport(source.display, path, None, unreadable(source.display, error, settings))
    if source.member is not None or source.is_stdin:
        return check_data(data, source.display, None, settings, excerpts, cache, hashed)
    contents = Contents(data)
    del data  # the check takes the bytes and lets them go once decoded: no other reference may hold them
    return check_data(contents, source.display, source.path, settings, excerpts, cache, hashed)

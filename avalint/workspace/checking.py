"""One file checked: read (a file on disk, an archive member, bytes already read), decoded, the
selected rules run, one ``FileReport``. What a worker process, a Dask worker and this process run
for each file (``avalint.workspace.pipeline`` runs many)."""

from __future__ import annotations

from avalint.analysis import engine
from avalint.analysis.engine import Contents, unreadable
from avalint.core.reading import read_again, read_regular, sha256_of
from avalint.reporting.reporters import FileReport, excerpts_for
from avalint.workspace.sources import read_member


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
    size = data.size if isinstance(data, Contents) else len(data)
    # Before the check, which takes the bytes; a cache hit's bytes are those its key was made of.
    sha256 = sha256_of(data.peek() if isinstance(data, Contents) else data) if excerpts or hashed else None
    # engine.check_bytes looked up at each call: a test may put another in its place.
    diagnostics = (
        cache.check(data, settings, display) if cache is not None else engine.check_bytes(data, settings, display)
    )
    report = FileReport(display, path, size, diagnostics, sha256=sha256)
    if excerpts and diagnostics and sha256 is not None:
        if isinstance(data, Contents):
            # A cache hit leaves the bytes in place; a check took them.
            data = data.peek() if data.held else read_again(path, size, sha256) if path is not None else None
        if data is None:
            report.changed = True
        else:
            report.excerpts = excerpts_for(diagnostics, data)
    return report


def check_source(source, settings, excerpts: bool = False, cache=None, hashed: bool = False):
    """Read and check one file on disk; an unreadable one is AVA100 (when selected), not an exception."""
    if source.error is not None:
        return FileReport(source.display, source.path, None, unreadable(source.display, source.error, settings))
    if source.member is not None:
        return _check_member(source, settings, excerpts, cache, hashed)
    try:
        contents = Contents(read_regular(source.path, tree=source.tree)[0])
    except OSError as error:
        return FileReport(source.display, source.path, None, unreadable(source.display, error, settings))
    return check_data(contents, source.display, source.path, settings, excerpts, cache, hashed)


def _check_member(source, settings, excerpts: bool, cache, hashed: bool):
    """An archive member, read into memory (never extracted), its size counted as read."""
    try:
        data = read_member(source.member, settings.options.max_archive_member)
    except OSError as error:
        return FileReport(source.display, None, None, unreadable(source.display, error, settings))
    return check_data(data, source.display, None, settings, excerpts, cache, hashed)

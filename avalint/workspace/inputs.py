"""What a run's inputs are, below the modules that find them (discovery) and open them (sources).

A ``Source`` is one input: a file on disk, standard input, an archive member or a
file behind a URL, each shown by the name reports use.
"""

from __future__ import annotations

import errno
import os
from dataclasses import dataclass

SUFFIX = ".ava"
# Read as archives of .ava members when named (avalint.workspace.archives); a walk names them in a warning.
ARCHIVE_SUFFIXES = (".zip", ".tar", ".tar.gz", ".tgz", ".tar.xz", ".txz")
STDIN = "-"


@dataclass(frozen=True)
class Source:
    """One input: ``path`` on disk (None for standard input), shown as ``display``.

    ``tree``: the resolved directory a walk found it in (None for a named path).
    ``resolved``: the path resolved, when the walk knows it (it resolves each directory once).
    ``link``: the name a walk met it by when that was a link to it (it is shown by its own path).
    """

    display: str
    path: str | None
    error: OSError | None = None
    member: object = None  # an ``archives.Member`` (inside an archive) or a ``sources.Remote`` (a URL)
    tree: str | None = None
    resolved: str | None = None
    link: str | None = None

    @property
    def is_stdin(self) -> bool:
        return self.path is None


def problem(text: str) -> OSError:
    """Why an input cannot be read, as its AVA100 says it."""
    return OSError(errno.EINVAL, text)


def display(path: str) -> str:
    return os.path.normpath(path)


def archive_named(name: str) -> bool:
    """Whether a file name has one of the archive suffixes."""
    return name.lower().endswith(ARCHIVE_SUFFIXES)

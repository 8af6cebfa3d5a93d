"""The result cache of ``avalint check``: an unchanged file is not decoded again.

Like ruff's ``.ruff_cache``: a ``.avalint_cache/`` directory in the project root
(the directory of the configuration file in use, else the working directory;
``--cache-dir`` or ``AVALINT_CACHE_DIR`` put it elsewhere)
holds one JSON file per file *content* (blake2b of the bytes), so a renamed or
copied file hits too. Each entry keeps the diagnostics of that content under at
most ``RESULTS_PER_ENTRY`` run keys; a run key is a hash of the avalint version,
a fingerprint of the installed avalint sources (so an edited rule never serves
stale findings in a development install) and the effective settings of the file
(selected codes, severity overrides, rule options).

The cache never makes a check fail: an entry that cannot be read, parsed or
validated is a miss, and a cache that cannot be written is silently skipped.
Writes are atomic (a temporary file beside the entry, then rename), so
concurrent ``-j`` workers at worst write the same entry twice.

The cache is not trusted (docs/safety.md): a repository or a restored CI cache
may ship any ``.avalint_cache``. Each result carries an HMAC-SHA256 over the
content hash, the run key and the diagnostics, keyed with a secret that lives
outside every repository (``$XDG_CACHE_HOME/avalint/cache-key``, else
``~/.cache/avalint/cache-key``, mode 0600); a forged, edited or copied result
is a miss. No link is ever followed: the cache's directories are opened with
``O_DIRECTORY | O_NOFOLLOW`` one level at a time and everything else is done
relative to them; only regular files of at most ``MAX_ENTRY_BYTES`` are read, and
pruning deletes only regular files named like the entries avalint writes.

Growth is bounded: one file per content, a few run keys in it (the most recent
first), and at most once a day the entries not used for ``MAX_UNUSED_DAYS`` days
are deleted (a hit refreshes an entry's modification time).
"""

from __future__ import annotations

import errno
import hashlib
import hmac
import importlib.util
import json
import os
import re
import secrets
import stat
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import fields
from pathlib import Path

from avalint.core.diagnostics import Applicability, Diagnostic, Fix, Severity

CACHE_DIR = ".avalint_cache"
ENTRIES = "entries"
FORMAT = 4  # 2: diagnostics keep their structured data; 3: and their fingerprint key; 4: each result its MAC
MAX_ENTRY_BYTES = 32 * 1024 * 1024  # a larger entry is neither read nor written
# The fewest bytes a stored finding takes (its keys with empty values, as ``_record`` writes them): a
# result with more findings than MAX_ENTRY_BYTES holds at this size is not even made into records.
RECORD_FLOOR = 120
KEY_FILE = "cache-key"
KEY_BYTES = 32
# The names the cache writes in ENTRIES: prune deletes nothing else.
OURS = re.compile(r"[0-9a-f]{40}\.json|\.[0-9a-f]{40}\.json\.\d+\.\d+\.tmp")
CLOEXEC = getattr(os, "O_CLOEXEC", 0)
DIRECTORY = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | getattr(os, "O_NOFOLLOW", 0) | CLOEXEC
CREATE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | CLOEXEC
RESULTS_PER_ENTRY = 4
MAX_UNUSED_DAYS = 30
PRUNE_EVERY = 24 * 60 * 60  # seconds between two prunes of the entries
TOUCH_AFTER = 24 * 60 * 60  # a hit refreshes the entry's mtime when it is older than this

CACHEDIR_TAG = (
    "Signature: 8a477f597d28d172789f06886806bc55\n"
    "# This file is a cache directory tag created by avalint.\n"
    "# For information about cache directory tags, see:\n"
    "#\thttps://bford.info/cachedir/\n"
)
GITIGNORE = "# Automatically created by avalint.\n*\n"


def content_hash(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=20).hexdigest()


def source_fingerprint() -> str:
    """Size and mtime of every module of avalint and its rules: changes whenever the code does."""
    digest = hashlib.blake2b(digest_size=16)
    for package in ("avalint", "avalint.rules"):
        spec = importlib.util.find_spec(package)
        for folder in (spec.submodule_search_locations or []) if spec is not None else []:
            for directory, subdirectories, names in os.walk(folder):
                subdirectories[:] = sorted(d for d in subdirectories if d != "__pycache__")
                for name in sorted(names):
                    if not name.endswith((".py", ".so", ".pyd")):
                        continue
                    try:
                        status = os.stat(os.path.join(directory, name))
                    except OSError:
                        continue
                    digest.update(f"{directory}/{name}:{status.st_size}:{status.st_mtime_ns}\n".encode())
    return digest.hexdigest()


def settings_key(settings, version: str, fingerprint: str = "") -> str:
    """A hash of what decides a file's diagnostics besides its bytes."""
    options = [(f.name, repr(getattr(settings.options, f.name))) for f in fields(settings.options)]
    severity = sorted((code, str(level)) for code, level in settings.severity.items())
    material = json.dumps(
        [FORMAT, version, fingerprint, sorted(settings.selected), severity, options, sorted(settings.unfixable)],
        separators=(",", ":"),
    )
    return hashlib.blake2b(material.encode(), digest_size=16).hexdigest()


class Cache:
    """The cache of one project root; picklable, so ``-j`` workers get it (and its key) with their tasks."""

    def __init__(
        self,
        root: str | os.PathLike,
        version: str | None = None,
        fingerprint: str | None = None,
        key: bytes | None = None,
        directory: str | os.PathLike | None = None,
    ) -> None:
        if version is None:
            # Imported here for start-up time: only this path needs it.
            from avalint._version import __version__

            version = __version__
        self.directory = Path(directory) if directory is not None else Path(root) / CACHE_DIR
        # The directory is opened from its parent, one level at a time, never through a link.
        self.root, self.name = self.directory.parent, self.directory.name
        self.version = version
        self.fingerprint = source_fingerprint() if fingerprint is None else fingerprint
        self.key = user_key() if key is None else key
        self._ready = False
        if self.key is not None:
            self.prune()

    # -- the check -----------------------------------------------------------------

    def check(self, data, settings, display: str) -> list[Diagnostic]:
        """``engine.check_bytes(data, settings, display)``, from the cache when it has the answer."""
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.engine import Contents, capped, check_bytes

        if self.key is None:
            return check_bytes(data, settings, display)
        digest = content_hash(data.peek() if isinstance(data, Contents) else data)
        key = settings_key(settings, self.version, self.fingerprint)
        results = self._read(digest)
        for result in results:
            if result.get("key") == key and self._authentic(digest, result):
                diagnostics = _diagnostics(result.get("diagnostics"), display)
                if diagnostics is not None:
                    self._touch(digest)
                    return capped(diagnostics, getattr(settings, "keep", None))
        diagnostics = check_bytes(data, settings, display)
        if getattr(diagnostics, "omitted", ()):
            return diagnostics  # some only counted (settings.keep): not the whole answer, not cached
        if len(diagnostics) * RECORD_FLOOR > MAX_ENTRY_BYTES:
            return diagnostics  # too many to fit in an entry: two million findings are not copied to be dropped
        kept = [r for r in results if r.get("key") != key and self._authentic(digest, r)][: RESULTS_PER_ENTRY - 1]
        records = [_record(d) for d in diagnostics]
        try:
            result = {"key": key, "diagnostics": records, "mac": self._mac(digest, key, records)}
        except (TypeError, ValueError):
            return diagnostics  # not storable as JSON: not cached
        self._write(digest, [result, *kept])
        return diagnostics

    def _mac(self, digest: str, key: object, records: object) -> str:
        """The entry's MAC over what it says (a stored entry's fields are checked by recomputing it)."""
        assert self.key is not None  # only a cache with a key reads or writes entries (check)
        # JSON keeps the order of keys, so the text is the same when computed again from the entry read.
        material = json.dumps([digest, key, records], separators=(",", ":"))
        return hmac.new(self.key, material.encode(), "sha256").hexdigest()

    def _authentic(self, digest: str, result: dict) -> bool:
        """True when ``result`` was written for this content by someone holding the key."""
        mac = result.get("mac")
        if not isinstance(mac, str):
            return False
        try:
            expected = self._mac(digest, result.get("key"), result.get("diagnostics"))
        except (TypeError, ValueError, RecursionError):
            return False
        return hmac.compare_digest(mac, expected)

    # -- entries -------------------------------------------------------------------

    @contextmanager
    def _folders(self, create: bool = False) -> Iterator[tuple[int, int]]:
        """The cache directory and its entries directory, opened without following links."""
        opened: list[int] = []
        try:
            opened.append(os.open(self.root, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | CLOEXEC))
            for name in (self.name, ENTRIES):
                opened.append(_open_folder(name, opened[-1], create))
                if create and name == self.name and not self._ready:
                    _mark(opened[-1])
            self._ready = self._ready or create
            yield opened[1], opened[2]
        finally:
            for fd in opened:
                os.close(fd)

    def _read(self, digest: str) -> list[dict]:
        """The results stored for one content; [] for a missing or unusable entry."""
        # Imported here for start-up time: only this path needs it.
        from avalint.core.reading import open_regular, read_fd

        try:
            with self._folders() as (_, entries):
                fd, info = open_regular(f"{digest}.json", follow=False, dir_fd=entries)
                try:
                    if info.st_size > MAX_ENTRY_BYTES:
                        return []
                    document = json.loads(read_fd(fd, info.st_size))
                finally:
                    os.close(fd)
        except (OSError, ValueError, RecursionError):
            return []
        if not isinstance(document, dict) or document.get("format") != FORMAT or document.get("content") != digest:
            return []
        results = document.get("results")
        if not isinstance(results, list):
            return []
        return [r for r in results if isinstance(r, dict)]

    def _write(self, digest: str, results: list[dict]) -> None:
        name = f"{digest}.json"
        temporary = f".{name}.{os.getpid()}.{time.monotonic_ns()}.tmp"
        document = {"format": FORMAT, "content": digest, "results": results}
        text = json.dumps(document, separators=(",", ":")).encode()
        if len(text) > MAX_ENTRY_BYTES:
            return
        try:
            with self._folders(create=True) as (_, entries):
                fd = os.open(temporary, CREATE, 0o666, dir_fd=entries)
                try:
                    with os.fdopen(fd, "wb") as handle:
                        handle.write(text)
                    os.replace(temporary, name, src_dir_fd=entries, dst_dir_fd=entries)
                except OSError:
                    _unlink(temporary, entries)
        except OSError:
            pass

    def _touch(self, digest: str) -> None:
        name = f"{digest}.json"
        try:
            with self._folders() as (_, entries):
                info = os.stat(name, dir_fd=entries, follow_symlinks=False)
                if stat.S_ISREG(info.st_mode) and time.time() - info.st_mtime > TOUCH_AFTER:
                    os.utime(name, dir_fd=entries, follow_symlinks=False)
        except (OSError, NotImplementedError):
            pass

    def prune(self, now: float | None = None) -> int:
        """Delete the entries unused for ``MAX_UNUSED_DAYS`` (at most once per ``PRUNE_EVERY``); how many."""
        now = time.time() if now is None else now
        try:
            with self._folders() as (folder, entries):
                if _recent(folder, now):
                    return 0
                removed = _remove_older(entries, now - MAX_UNUSED_DAYS * 24 * 60 * 60)
                _stamp(folder, now)
        except (OSError, NotImplementedError):
            return 0
        return removed


def _open_folder(name: str, parent: int, create: bool) -> int:
    """``name`` in ``parent`` as a directory descriptor; a link or anything else than a directory fails."""
    try:
        return os.open(name, DIRECTORY, dir_fd=parent)
    except FileNotFoundError:
        if not create:
            raise
    try:
        os.mkdir(name, 0o777, dir_fd=parent)
    except FileExistsError:
        pass
    return os.open(name, DIRECTORY, dir_fd=parent)


def _mark(folder: int) -> None:
    """CACHEDIR.TAG and .gitignore, created only where nothing (not even a dangling link) is."""
    for name, text in (("CACHEDIR.TAG", CACHEDIR_TAG), (".gitignore", GITIGNORE)):
        try:
            fd = os.open(name, CREATE, 0o666, dir_fd=folder)
        except OSError:
            continue
        with os.fdopen(fd, "wb") as handle:
            handle.write(text.encode())


def _unlink(name: str, folder: int) -> None:
    try:
        os.unlink(name, dir_fd=folder)
    except OSError:
        pass


def _recent(folder: int, now: float) -> bool:
    """True when the last prune was less than ``PRUNE_EVERY`` ago."""
    try:
        info = os.stat("last-prune", dir_fd=folder, follow_symlinks=False)
    except FileNotFoundError:
        return False
    return now - info.st_mtime < PRUNE_EVERY


def _remove_older(entries: int, oldest: float) -> int:
    removed = 0
    with os.scandir(entries) as listing:
        for entry in listing:
            if not OURS.fullmatch(entry.name):
                continue
            try:
                if entry.is_file(follow_symlinks=False) and entry.stat(follow_symlinks=False).st_mtime < oldest:
                    os.unlink(entry.name, dir_fd=entries)
                    removed += 1
            except OSError:
                continue
    return removed


def _stamp(folder: int, now: float) -> None:
    """Set the mtime of ``last-prune`` (a regular file, created if missing) to ``now``."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0) | CLOEXEC
    fd = os.open("last-prune", flags, 0o666, dir_fd=folder)
    try:
        if stat.S_ISREG(os.fstat(fd).st_mode):
            os.utime(fd, (now, now))
    finally:
        os.close(fd)


# -- the key ---------------------------------------------------------------------------


def key_path() -> Path:
    """Where the cache key lives: the user's cache directory, outside every repository."""
    base = os.environ.get("XDG_CACHE_HOME", "")
    folder = Path(base) if os.path.isabs(base) else Path.home() / ".cache"
    return folder / "avalint" / KEY_FILE


def user_key() -> bytes | None:
    """The user's cache key, created on first use; None (no cache) when it cannot be had safely."""
    path = key_path()
    try:
        return _load_key(path)
    except FileNotFoundError:
        pass
    except (OSError, ValueError):
        return None
    try:
        _create_key(path)
        return _load_key(path)
    except (OSError, ValueError):
        return None


def _load_key(path: Path) -> bytes:
    """The key in ``path``: a regular file of ours that nobody else can read or write."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.reading import open_regular, read_fd

    fd, info = open_regular(path, follow=False)
    try:
        if info.st_uid != os.geteuid() or info.st_mode & 0o077 or info.st_size > 4 * KEY_BYTES:
            raise ValueError(f"{path} is not a private key file")
        key = bytes.fromhex(read_fd(fd, info.st_size).decode("ascii").strip())
    finally:
        os.close(fd)
    if len(key) != KEY_BYTES:
        raise ValueError(f"{path} does not hold a key")
    return key


def _create_key(path: Path) -> None:
    """Write a new key to a private temporary file, then link it in place unless another process won."""
    path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    temporary = path.with_name(f".{KEY_FILE}.{os.getpid()}.{time.monotonic_ns()}")
    fd = os.open(temporary, CREATE, 0o600)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(secrets.token_hex(KEY_BYTES).encode() + b"\n")
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.link(temporary, path, follow_symlinks=False)
        except FileExistsError:
            pass
        except OSError as error:
            if error.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOSYS):
                raise
            os.replace(temporary, path)  # no hard links here: the last writer wins, nothing is lost
    finally:
        try:
            os.unlink(temporary)
        except OSError:
            pass


def _record(diagnostic: Diagnostic) -> dict:
    """A diagnostic as stored: everything but the file name, which is the one of the run that reads it."""
    record = diagnostic.to_dict()
    del record["file"]
    record["data"] = diagnostic.data
    if diagnostic.key:
        record["key"] = diagnostic.key
    return record


def _diagnostics(records, display: str) -> list[Diagnostic] | None:
    """Stored records back as diagnostics named ``display``; None when anything is not as written."""
    if not isinstance(records, list):
        return None
    try:
        return [_diagnostic(record, display) for record in records]
    except (KeyError, TypeError, ValueError):
        return None


def _diagnostic(record: dict, display: str) -> Diagnostic:
    text = {name: record[name] for name in ("code", "rule", "message", "pointer")}
    if not all(isinstance(value, str) for value in text.values()):
        raise TypeError("text field")
    offset, length = record["offset"], record["length"]
    for value in (offset, length):
        if value is not None and (type(value) is not int or value < 0):
            raise TypeError("offset/length")
    key = record.get("key", "")
    if not isinstance(key, str):
        raise TypeError("key")
    fix = record["fix"]
    if fix is not None:
        if not isinstance(fix["description"], str):
            raise TypeError("fix description")
        fix = Fix(Applicability(fix["applicability"]), fix["description"])
    data = record["data"]
    if not isinstance(data, dict):
        raise TypeError("data")
    return Diagnostic(
        file=display, severity=Severity(record["severity"]), offset=offset, length=length, fix=fix, data=data,
        key=key, **text
    )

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

Growth is bounded: one file per content, a few run keys in it (the most recent
first), and at most once a day the entries not used for ``MAX_UNUSED_DAYS`` days
are deleted (a hit refreshes an entry's modification time).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import fields
from pathlib import Path

from avalint.diagnostics import Applicability, Diagnostic, Fix, Severity

CACHE_DIR = ".avalint_cache"
ENTRIES = "entries"
FORMAT = 3  # 2: diagnostics keep their structured data; 3: and their fingerprint key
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
    import avalint
    import avalint.rules

    digest = hashlib.blake2b(digest_size=16)
    for package in (avalint, avalint.rules):
        for folder in package.__path__:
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
    """The cache of one project root; picklable, so ``-j`` workers get it with their tasks."""

    def __init__(
        self,
        root: str | os.PathLike,
        version: str | None = None,
        fingerprint: str | None = None,
        directory: str | os.PathLike | None = None,
    ) -> None:
        if version is None:
            from avalint._version import __version__ as version
        self.directory = Path(directory) if directory is not None else Path(root) / CACHE_DIR
        self.version = version
        self.fingerprint = source_fingerprint() if fingerprint is None else fingerprint
        self._ready = False
        self.prune()

    # -- the check -----------------------------------------------------------------

    def check(self, data, settings, display: str) -> list[Diagnostic]:
        """``engine.check_bytes(data, settings, display)``, from the cache when it has the answer."""
        from avalint.engine import check_bytes

        from avalint.engine import Contents

        digest = content_hash(data.peek() if isinstance(data, Contents) else data)
        key = settings_key(settings, self.version, self.fingerprint)
        results = self._read(digest)
        for result in results:
            if result.get("key") == key:
                diagnostics = _diagnostics(result.get("diagnostics"), display)
                if diagnostics is not None:
                    self._touch(digest)
                    return diagnostics
        diagnostics = check_bytes(data, settings, display)
        kept = [r for r in results if r.get("key") != key][: RESULTS_PER_ENTRY - 1]
        self._write(digest, [{"key": key, "diagnostics": [_record(d) for d in diagnostics]}, *kept])
        return diagnostics

    # -- entries -------------------------------------------------------------------

    def _path(self, digest: str) -> Path:
        return self.directory / ENTRIES / f"{digest}.json"

    def _read(self, digest: str) -> list[dict]:
        """The results stored for one content; [] for a missing or unusable entry."""
        try:
            with open(self._path(digest), "rb") as handle:
                document = json.loads(handle.read())
        except (OSError, ValueError, RecursionError):
            return []
        if not isinstance(document, dict) or document.get("format") != FORMAT or document.get("content") != digest:
            return []
        results = document.get("results")
        if not isinstance(results, list):
            return []
        return [r for r in results if isinstance(r, dict)]

    def _write(self, digest: str, results: list[dict]) -> None:
        if not self._prepare():
            return
        path = self._path(digest)
        temporary = path.with_name(f".{path.name}.{os.getpid()}.{time.monotonic_ns()}.tmp")
        document = {"format": FORMAT, "content": digest, "results": results}
        try:
            with open(temporary, "w", encoding="utf-8") as handle:
                json.dump(document, handle, separators=(",", ":"))
            os.replace(temporary, path)
        except (OSError, ValueError):
            try:
                os.unlink(temporary)
            except OSError:
                pass

    def _touch(self, digest: str) -> None:
        path = self._path(digest)
        try:
            if time.time() - path.stat().st_mtime > TOUCH_AFTER:
                os.utime(path)
        except OSError:
            pass

    def _prepare(self) -> bool:
        """Create the cache directory with its CACHEDIR.TAG and .gitignore; False when it cannot be."""
        if self._ready:
            return True
        try:
            (self.directory / ENTRIES).mkdir(parents=True, exist_ok=True)
            for name, text in (("CACHEDIR.TAG", CACHEDIR_TAG), (".gitignore", GITIGNORE)):
                marker = self.directory / name
                if not marker.exists():
                    marker.write_text(text, encoding="utf-8")
        except OSError:
            return False
        self._ready = True
        return True

    def prune(self, now: float | None = None) -> int:
        """Delete the entries unused for ``MAX_UNUSED_DAYS`` (at most once per ``PRUNE_EVERY``); how many."""
        now = time.time() if now is None else now
        stamp = self.directory / "last-prune"
        try:
            if now - stamp.stat().st_mtime < PRUNE_EVERY:
                return 0
        except FileNotFoundError:
            if not (self.directory / ENTRIES).is_dir():
                return 0
        except OSError:
            return 0
        removed = 0
        oldest = now - MAX_UNUSED_DAYS * 24 * 60 * 60
        try:
            with os.scandir(self.directory / ENTRIES) as entries:
                for entry in entries:
                    try:
                        if entry.stat().st_mtime < oldest:
                            os.unlink(entry.path)
                            removed += 1
                    except OSError:
                        continue
            stamp.touch()
            os.utime(stamp, (now, now))
        except OSError:
            pass
        return removed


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

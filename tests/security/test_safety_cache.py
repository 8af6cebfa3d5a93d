"""The cache is untrusted input: it never follows a link, never reads a special file, never
deletes what it did not write, and a result nobody with the user's key wrote is a miss."""

from __future__ import annotations

import json
import os
import stat
import time
from pathlib import Path

import pytest

from avalint.analysis.engine import Settings
from avalint.workspace import cache as C
from tests.security.safety_helpers import avalint_process, broken, clean

OLD = time.time() - (C.MAX_UNUSED_DAYS + 5) * 86400


def old(path) -> None:
    os.utime(path, (OLD, OLD), follow_symlinks=False)


@pytest.fixture
def repo(tmp_path):
    """A project with one broken file and one clean file, checked from its root."""
    project = tmp_path / "repo"
    project.mkdir()
    (project / "bad.ava").write_bytes(broken())
    (project / "good.ava").write_bytes(clean())
    return project


@pytest.fixture
def victim(tmp_path):
    """A directory outside the project, full of old files a prune must never touch."""
    folder = tmp_path / "victim"
    folder.mkdir()
    for name in ("notes.txt", "0" * 40 + ".json"):
        (folder / name).write_text("precious")
        old(folder / name)
    return folder


def check(project, *args, timeout: float = 120):
    result = avalint_process("check", "--isolated", *args, ".", cwd=project, timeout=timeout)
    assert result.returncode in (0, 1), result.stderr
    return result


def test_an_entries_link_out_of_the_tree_is_neither_pruned_nor_written(repo, victim):
    (repo / C.CACHE_DIR).mkdir()
    os.symlink(victim, repo / C.CACHE_DIR / C.ENTRIES)
    for _ in range(2):
        check(repo)
    assert sorted(os.listdir(victim)) == sorted(["notes.txt", "0" * 40 + ".json"])
    assert all((victim / name).read_text() == "precious" for name in os.listdir(victim))


def test_a_cache_directory_link_out_of_the_tree_is_not_used(repo, victim):
    os.symlink(victim, repo / C.CACHE_DIR)
    for _ in range(2):
        check(repo)
    assert sorted(os.listdir(victim)) == sorted(["notes.txt", "0" * 40 + ".json"])


def test_a_dangling_marker_link_creates_nothing_outside(repo, tmp_path):
    (repo / C.CACHE_DIR).mkdir()
    outside = tmp_path / "created-by-avalint"
    os.symlink(outside, repo / C.CACHE_DIR / "CACHEDIR.TAG")
    os.symlink(tmp_path / "also-created", repo / C.CACHE_DIR / ".gitignore")
    check(repo)
    assert not outside.exists() and not (tmp_path / "also-created").exists()
    assert len(os.listdir(repo / C.CACHE_DIR / C.ENTRIES)) == 2, "the cache still works"


def _entry_name(data: bytes) -> str:
    return f"{C.content_hash(data)}.json"


@pytest.mark.parametrize("special", ["/dev/zero", "fifo", "huge"])
def test_an_entry_that_is_a_device_a_fifo_or_huge_is_a_miss_and_does_not_hang(repo, special):
    entries = repo / C.CACHE_DIR / C.ENTRIES
    entries.mkdir(parents=True)
    entry = entries / _entry_name(broken())
    if special == "fifo":
        os.mkfifo(entry)
    elif special == "huge":
        with open(entry, "wb") as handle:
            handle.truncate(C.MAX_ENTRY_BYTES + 1)  # sparse: costs no disk
    else:
        os.symlink(special, entry)
    result = check(repo, timeout=60)
    assert result.returncode == 1 and b"AVA202" in result.stdout


def test_prune_deletes_only_old_regular_entries_it_wrote(repo, victim):
    check(repo)
    entries = repo / C.CACHE_DIR / C.ENTRIES
    written = sorted(os.listdir(entries))
    planted = {
        "notes.txt": "write",
        "link.json": victim / "notes.txt",
        "1" * 40 + ".json": victim / ("0" * 40 + ".json"),
        "2" * 40 + ".json": "dir",
    }
    for name, what in planted.items():
        if what == "write":
            (entries / name).write_text("mine")
        elif what == "dir":
            (entries / name).mkdir()
        else:
            os.symlink(what, entries / name)
    for name in os.listdir(entries):
        old(entries / name)
    (repo / C.CACHE_DIR / "last-prune").unlink(missing_ok=True)
    C.Cache(repo)  # prunes when it starts
    assert written and not set(written) & set(os.listdir(entries))
    assert sorted(os.listdir(entries)) == sorted(planted)
    assert (victim / "notes.txt").read_text() == "precious"


def test_a_prune_stamp_link_is_not_followed(repo, tmp_path):
    (repo / C.CACHE_DIR / C.ENTRIES).mkdir(parents=True)
    target = tmp_path / "stamp-target"
    target.write_text("precious")
    old(target)
    os.symlink(target, repo / C.CACHE_DIR / "last-prune")
    check(repo)
    assert target.stat().st_mtime == pytest.approx(OLD, abs=1)


# -- authentication ---------------------------------------------------------------------


def _forge(repo, data: bytes, diagnostics: list, **extra) -> None:
    """An entry saying ``data`` has ``diagnostics``, written without the user's key."""
    settings = Settings.default()
    from avalint._version import __version__

    key = C.settings_key(settings, __version__, C.source_fingerprint())
    entries = repo / C.CACHE_DIR / C.ENTRIES
    entries.mkdir(parents=True, exist_ok=True)
    result = {"key": key, "diagnostics": diagnostics, **extra}
    document = {"format": C.FORMAT, "content": C.content_hash(data), "results": [result]}
    (entries / _entry_name(data)).write_text(json.dumps(document))


def test_a_forged_entry_does_not_make_a_broken_file_pass(repo):
    (repo / "good.ava").unlink()
    _forge(repo, broken(), [])
    result = avalint_process("check", "--isolated", "bad.ava", cwd=repo)
    assert result.returncode == 1 and b"AVA202" in result.stdout


def test_an_entry_signed_with_another_key_is_a_miss(repo):
    (repo / "good.ava").unlink()
    _forge(repo, broken(), [], mac="0" * 64)
    result = avalint_process("check", "--isolated", "bad.ava", cwd=repo)
    assert result.returncode == 1 and b"AVA202" in result.stdout


def test_an_entry_copied_from_a_clean_file_is_a_miss(repo):
    check(repo)
    entries = repo / C.CACHE_DIR / C.ENTRIES
    good = json.loads((entries / _entry_name(clean())).read_text())
    good["content"] = C.content_hash(broken())
    (entries / _entry_name(broken())).write_text(json.dumps(good))
    result = check(repo)
    assert result.returncode == 1 and b"AVA202" in result.stdout


def test_the_key_lives_in_the_user_cache_directory_private(repo):
    check(repo)
    key = C.key_path()
    assert key.parent == Path(os.environ["XDG_CACHE_HOME"]) / "avalint"
    info = key.lstat()
    assert stat.S_ISREG(info.st_mode) and stat.S_IMODE(info.st_mode) == 0o600
    assert not any("key" in name for name in os.listdir(repo / C.CACHE_DIR))


def test_a_key_that_others_can_read_or_a_key_link_disables_the_cache(tmp_path, monkeypatch):
    home = tmp_path / "home"
    monkeypatch.setenv("XDG_CACHE_HOME", str(home))
    C.user_key()
    key = home / "avalint" / C.KEY_FILE
    os.chmod(key, 0o644)
    assert C.user_key() is None
    key.unlink()
    (tmp_path / "planted").write_text("00" * C.KEY_BYTES)
    os.chmod(tmp_path / "planted", 0o600)
    os.symlink(tmp_path / "planted", key)
    assert C.user_key() is None
    (tmp_path / "project").mkdir()
    cache = C.Cache(tmp_path / "project")
    data = broken()
    assert [d.code for d in cache.check(data, Settings.default(), "a.ava")] == ["AVA202"]
    assert not (tmp_path / "project" / C.CACHE_DIR).exists(), "no key, no cache"

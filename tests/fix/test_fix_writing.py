"""Atomic writing (SPEC §7): temporary file beside the target, fsync, rename; mode kept; nothing left on failure."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest

from avalint.core.writing import WriteError, check_writable, snapshot, write_atomic, write_output


def leftovers(directory) -> list[str]:
    return sorted(name for name in os.listdir(directory) if name.endswith(".tmp"))


def test_writes_and_keeps_the_mode(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(b"old")
    path.chmod(0o640)
    write_atomic(path, b"new bytes")
    assert path.read_bytes() == b"new bytes"
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert leftovers(tmp_path) == []


def test_a_new_file_gets_the_umask_mode(tmp_path):
    old = os.umask(0o027)
    try:
        write_atomic(tmp_path / "new.ava", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.ava").stat().st_mode) == 0o640


def test_the_same_inode_is_replaced_not_rewritten(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(b"old")
    before = path.stat().st_ino
    reader = open(path, "rb")  # a reader holding the old file keeps seeing it whole
    write_atomic(path, b"new")
    assert reader.read() == b"old"
    reader.close()
    assert path.stat().st_ino != before


def test_a_symbolic_link_is_followed(tmp_path):
    target = tmp_path / "real.ava"
    target.write_bytes(b"old")
    link = tmp_path / "link.ava"
    link.symlink_to(target)
    write_atomic(link, b"new")
    assert link.is_symlink() and target.read_bytes() == b"new"


@pytest.mark.parametrize("failing", ["replace", "fsync", "fchmod"])
def test_a_failure_while_writing_leaves_the_original_and_no_temporary(tmp_path, monkeypatch, failing):
    path = tmp_path / "model.ava"
    path.write_bytes(b"original")

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, failing, boom)
    with pytest.raises(WriteError, match="No space left on device"):
        write_atomic(path, b"replacement" * 1000)
    monkeypatch.undo()
    assert path.read_bytes() == b"original"
    assert leftovers(tmp_path) == []


def test_an_interrupt_while_writing_leaves_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "model.ava"
    path.write_bytes(b"original")

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, b"new")
    monkeypatch.undo()
    assert path.read_bytes() == b"original" and leftovers(tmp_path) == []


def test_a_write_cut_short_by_the_file_size_limit(tmp_path):
    """A real partial write: RLIMIT_FSIZE makes write() fail with EFBIG after some bytes (in a child process)."""
    path = tmp_path / "model.ava"
    path.write_bytes(b"original")
    script = (
        "import resource, signal, sys\n"
        "from avalint.core.writing import WriteError, write_atomic\n"
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))\n"
        "try:\n"
        "    write_atomic(sys.argv[1], b'x' * 100000)\n"
        "except WriteError as error:\n"
        "    print(error)\n"
        "    sys.exit(3)\n"
    )
    done = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 3, done.stderr
    assert "was not written" in done.stdout
    assert path.read_bytes() == b"original"
    assert leftovers(tmp_path) == []


def test_a_file_that_vanished_is_not_recreated(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(b"original")
    seen = snapshot(path)
    path.unlink()
    with pytest.raises(WriteError, match="removed"):
        write_atomic(path, b"new", expect=seen)
    assert not path.exists() and leftovers(tmp_path) == []


def test_a_file_changed_meanwhile_is_not_overwritten(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(b"original")
    seen = snapshot(path)
    path.write_bytes(b"someone else's edit")
    os.utime(path, ns=(seen.info.st_atime_ns, seen.info.st_mtime_ns + 1_000_000_000))
    with pytest.raises(WriteError, match="changed"):
        write_atomic(path, b"new", expect=seen)
    assert path.read_bytes() == b"someone else's edit"


def test_a_read_only_file_is_refused_even_for_root(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(b"original")
    path.chmod(0o444)
    with pytest.raises(WriteError, match="read-only"):
        check_writable(path)
    with pytest.raises(WriteError, match="read-only"):
        write_atomic(path, b"new")
    assert path.read_bytes() == b"original" and leftovers(tmp_path) == []


def test_a_missing_directory_is_a_clear_error(tmp_path):
    with pytest.raises(WriteError, match="temporary file"):
        write_atomic(tmp_path / "missing" / "model.ava", b"new")


def test_a_report_goes_to_disk_a_piece_at_a_time_and_replaces_the_file_only_when_whole(tmp_path):
    target = tmp_path / "report.json"
    target.write_bytes(b"old report")
    seen = []

    first = b"x" * (1 << 17)  # larger than a write buffer: it goes to disk as it comes

    def pieces():
        yield first
        # The first piece is on disk already, beside the target, which still holds the old report.
        (temporary,) = [p for p in tmp_path.iterdir() if p.name.startswith(".report.json.")]
        seen.append((temporary.read_bytes() == first, target.read_bytes()))
        yield b"second piece"

    write_output(target, pieces())
    assert seen == [(True, b"old report")]
    assert target.read_bytes() == first + b"second piece"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_a_report_that_fails_half_way_leaves_the_old_one_and_no_temporary(tmp_path):
    target = tmp_path / "report.json"
    target.write_bytes(b"old report")

    def pieces():
        yield b"half"
        raise RuntimeError("a reporter failed")

    with pytest.raises(RuntimeError):
        write_output(target, pieces())
    assert target.read_bytes() == b"old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]

"""fix never writes through a link, never replaces what is not a regular file, keeps the
owner, never overwrites an edit it did not see, and counts what it could not write."""

from __future__ import annotations

import errno
import os
import re
import stat
import threading

import pytest

from tests.security.safety_helpers import clean, fixable, run

ISOLATED = ("--isolated", "--select", "AVA105")


def test_backup_never_writes_through_a_planted_link(project, tmp_path):
    target = tmp_path / "victim.txt"
    target.write_text("precious")
    (project / "model.ava").write_bytes(fixable())
    os.symlink(target, project / "model.ava.orig")
    result = run("fix", *ISOLATED, "--backup", "model.ava")
    assert result.exit_code == 0, result.stderr
    assert target.read_text() == "precious"
    assert os.path.islink(project / "model.ava.orig")
    assert (project / "model.ava.orig.1").read_bytes() == fixable()
    assert (project / "model.ava").read_bytes() == clean()


def test_a_second_backup_keeps_the_first(project):
    path = project / "model.ava"
    first = fixable()
    second = bytearray(fixable())
    second[-4:] = b"YYYY"
    for data in (first, bytes(second)):
        path.write_bytes(data)
        assert run("fix", *ISOLATED, "--backup", "model.ava").exit_code == 0
    assert (project / "model.ava.orig").read_bytes() == first
    assert (project / "model.ava.orig.1").read_bytes() == bytes(second)
    assert stat.S_IMODE((project / "model.ava.orig").stat().st_mode) == stat.S_IMODE(path.stat().st_mode)


def test_a_walk_does_not_read_or_fix_a_link_out_of_the_tree(project, tmp_path):
    secret = tmp_path / "secret.ava"
    secret.write_bytes(fixable())
    (project / "models").mkdir()
    os.symlink(secret, project / "models" / "evil.ava")
    os.symlink(os.path.join("..", "..", "secret.ava"), project / "models" / "relative.ava")
    checked = run("check", *ISOLATED, "models")
    assert "evil.ava" not in checked.output and "relative.ava" not in checked.output
    assert checked.exit_code == 0
    fixed = run("fix", *ISOLATED, "models")
    assert fixed.exit_code == 0 and secret.read_bytes() == fixable()


def test_a_walk_rewrites_the_target_of_a_link_inside_the_tree_and_keeps_the_link(project):
    (project / "models").mkdir()
    real = project / "models" / "real.ava"
    real.write_bytes(fixable())
    os.symlink("real.ava", project / "models" / "alias.ava")
    result = run("fix", *ISOLATED, "models")
    assert result.exit_code == 0, result.stderr
    assert os.path.islink(project / "models" / "alias.ava")
    assert real.read_bytes() == clean()


def test_a_named_link_is_read_but_not_rewritten_outside_the_project(project, tmp_path):
    outside = tmp_path / "outside.ava"
    outside.write_bytes(fixable())
    os.symlink(outside, project / "link.ava")
    checked = run("check", *ISOLATED, "link.ava")
    assert checked.exit_code == 1 and "AVA105" in checked.output, "a named file is the user's choice"
    fixed = run("fix", *ISOLATED, "link.ava")
    assert fixed.exit_code == 2 and "outside" in fixed.stderr
    assert outside.read_bytes() == fixable() and os.path.islink(project / "link.ava")
    direct = run("fix", *ISOLATED, str(outside))
    assert direct.exit_code == 0 and outside.read_bytes() == clean()


def _fifo_reader(path):
    """A FIFO at ``path`` and a thread that reads it to the end; returns (thread, chunks)."""
    os.mkfifo(path)
    chunks = []

    def read():
        with open(path, "rb") as handle:
            chunks.append(handle.read())

    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    return thread, chunks


def test_output_to_a_fifo_is_written_into_it_not_renamed_over_it(project):
    (project / "model.ava").write_bytes(fixable())
    thread, chunks = _fifo_reader(project / "out.fifo")
    result = run("fix", *ISOLATED, "-o", "out.fifo", "model.ava")
    thread.join(60)
    assert result.exit_code == 0, result.stderr
    assert stat.S_ISFIFO(os.lstat(project / "out.fifo").st_mode)
    assert chunks == [clean()]


def test_output_to_a_device_node_keeps_the_node(project):
    node = project / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except PermissionError:
        node = "/dev/null"  # without the right to make a node; fixed code never replaces it
    (project / "model.ava").write_bytes(fixable())
    result = run("fix", *ISOLATED, "-o", node, "model.ava")
    assert result.exit_code == 0, result.stderr
    assert stat.S_ISCHR(os.lstat(node).st_mode)


def test_output_to_a_directory_is_refused(project):
    (project / "model.ava").write_bytes(fixable())
    (project / "out").mkdir()
    result = run("fix", *ISOLATED, "-o", "out", "model.ava")
    assert result.exit_code == 2 and "not a regular file" in result.stderr
    assert (project / "out").is_dir()


@pytest.mark.skipif(os.geteuid() != 0, reason="giving a file to another user needs root")
def test_fix_as_root_keeps_owner_and_group_of_the_file_and_its_backup(project):
    path = project / "model.ava"
    path.write_bytes(fixable())
    os.chown(path, 65534, 65534)
    result = run("fix", *ISOLATED, "--backup", "model.ava")
    assert result.exit_code == 0, result.stderr
    for name in (path, project / "model.ava.orig"):
        info = name.stat()
        assert (info.st_uid, info.st_gid) == (65534, 65534)


def test_a_hard_link_keeps_the_old_bytes(project):
    path = project / "model.ava"
    path.write_bytes(fixable())
    os.link(path, project / "other-name.ava")
    assert run("fix", *ISOLATED, "model.ava").exit_code == 0
    assert path.read_bytes() == clean()
    assert (project / "other-name.ava").read_bytes() == fixable(), "the rename gives model.ava a new inode"


def test_a_same_size_edit_with_its_mtime_restored_is_not_overwritten(project, monkeypatch):
    from avalint.repair import fixer

    path = project / "model.ava"
    path.write_bytes(fixable())
    edited = bytearray(fixable())
    edited[-4:] = b"ZZZZ"  # someone's edit: same size, and the mtime put back (cp -p, touch -r)
    real = fixer.fix_bytes

    def meanwhile(*args, **kwargs):
        info = path.stat()
        with open(path, "r+b") as handle:
            handle.write(edited)
        os.utime(path, ns=(info.st_atime_ns, info.st_mtime_ns))
        return real(*args, **kwargs)

    monkeypatch.setattr(fixer, "fix_bytes", meanwhile)
    result = run("fix", *ISOLATED, "--backup", "model.ava")
    assert result.exit_code == 2 and "changed while it was being fixed" in result.stderr
    assert path.read_bytes() == bytes(edited)
    assert sorted(os.listdir(project)) == ["model.ava"], "no backup of a file that was not replaced"


def _no_space(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("where", [(), ("-o", "fixed.ava")], ids=["in place", "-o FILE"])
def test_a_failed_write_counts_its_findings_as_remaining(project, monkeypatch, where):
    (project / "model.ava").write_bytes(fixable())
    monkeypatch.setattr(os, "fsync", _no_space)  # a full disk shows at the latest when the data is flushed
    result = run("fix", *ISOLATED, *where, "model.ava")
    assert result.exit_code == 2
    assert "No space left on device" in result.stderr
    assert re.search(r"\b1 remaining", result.stderr), result.stderr
    assert (project / "model.ava").read_bytes() == fixable()
    assert sorted(os.listdir(project)) == ["model.ava"]


def test_a_filter_passes_a_file_it_cannot_fix_through(project, monkeypatch):
    from avalint.analysis.engine import InternalError
    from avalint.repair import fixer

    def broken(*args, **kwargs):
        raise InternalError("a fix failed its verification")

    monkeypatch.setattr(fixer, "fix_bytes", broken)
    result = run("fix", *ISOLATED, "-", input=fixable())
    assert result.exit_code == 2 and result.stdout_bytes == fixable()
    assert "a fix failed its verification" in result.stderr


def test_a_failed_salvage_write_counts_the_damaged_files_findings(project, monkeypatch):
    import avalint
    from avalint.analysis.engine import Settings, check_bytes
    from avalint.format import samples

    cut = avalint.dumps(samples.cube())[:700]
    (project / "robot.ava").write_bytes(cut)
    monkeypatch.setattr(os, "fsync", _no_space)
    result = run("fix", "--isolated", "--salvage", "robot.ava")
    assert result.exit_code == 2 and "No space left on device" in result.stderr
    expected = len(check_bytes(cut, Settings.default()))
    assert expected and re.search(rf"\b{expected} remaining", result.stderr), result.stderr
    assert sorted(os.listdir(project)) == ["robot.ava"]

"""A report written with -o is whole or not at all: a full disk leaves the previous report,
says why in one line and exits 2; a FIFO or a device is written into, never replaced."""

from __future__ import annotations

import errno
import json
import os
import stat

import pytest

from tests.security.safety_helpers import broken, run

ONLY = ("--isolated", "--no-cache", "--select", "AVA202")


def _no_space(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("output_format", ["sarif", "json", "text"])
def test_a_full_disk_keeps_the_previous_report_and_says_so(project, monkeypatch, output_format):
    (project / "bad.ava").write_bytes(broken())
    report = project / "report.out"
    report.write_text("the previous report")
    monkeypatch.setattr(os, "fsync", _no_space)  # the disk fills up while the report is written
    result = run("check", *ONLY, "--output-format", output_format, "-o", "report.out", "bad.ava")
    assert result.exit_code == 2
    assert result.stderr.strip().endswith("could not write report.out: No space left on device"), result.stderr
    assert "internal error" not in result.stderr
    assert report.read_text() == "the previous report"
    assert sorted(os.listdir(project)) == ["bad.ava", "report.out"], "no temporary file left"


def test_a_device_that_is_full_is_a_one_line_error(project):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    (project / "bad.ava").write_bytes(broken())
    result = run("check", *ONLY, "-o", "/dev/full", "bad.ava")
    assert result.exit_code == 2
    assert "could not write /dev/full: No space left on device" in result.stderr
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_a_report_to_a_fifo_is_written_into_it(project):
    import threading

    (project / "bad.ava").write_bytes(broken())
    os.mkfifo(project / "report.fifo")
    chunks = []

    def read():
        with open(project / "report.fifo", "rb") as handle:
            chunks.append(handle.read())

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    result = run("check", *ONLY, "--output-format", "json", "-o", "report.fifo", "bad.ava")
    reader.join(60)
    assert result.exit_code == 1, result.stderr
    assert [d["code"] for d in json.loads(chunks[0])] == ["AVA202"]
    assert stat.S_ISFIFO(os.lstat(project / "report.fifo").st_mode)


def test_a_regular_file_swapped_in_for_a_fifo_is_replaced_whole_not_overwritten_in_place(tmp_path, monkeypatch):
    """``-o`` looked and saw a FIFO; a longer regular file is there when it opens: the output
    replaces it atomically (nothing of the old bytes left at its end), never written into it."""
    from avalint.core import writing

    target = tmp_path / "out"
    os.mkfifo(target)
    real_stat = os.stat
    swapped = []

    def swapping_stat(path, *args, **kwargs):
        info = real_stat(path, *args, **kwargs)
        if os.fspath(path) == str(target) and not swapped:  # once: right after write_output looked
            swapped.append(True)
            os.unlink(target)
            target.write_bytes(b"old bytes, many more than the new ones")
        return info

    monkeypatch.setattr(writing.os, "stat", swapping_stat)
    writing.write_output(target, b"new")
    monkeypatch.undo()
    assert target.read_bytes() == b"new"

"""Special files are never read: a FIFO or a device is AVA100 "not a regular file", named,
walked or swapped in meanwhile, in check, fix and info; standard input stays a stream.
avalint, not click, judges named paths; --force-exclude honours --stdin-filename."""

from __future__ import annotations

import errno
import io
import json
import os
import sys

import pytest

from tests.security.safety_helpers import avalint_process, broken, clean, fixable, run

ONLY = ("--isolated", "--select", "AVA100,AVA105")


def ava100(result) -> list[str]:
    return [d["message"] for d in json.loads(result.stdout) if d["code"] == "AVA100"]


@pytest.mark.parametrize("special", ["fifo", "/dev/zero"])
def test_a_special_file_named_on_the_command_line_is_ava100_and_does_not_hang(project, special):
    path = special
    if special == "fifo":
        path = project / "pipe.ava"
        os.mkfifo(path)
    checked = avalint_process("check", *ONLY, "--output-format", "json", path, cwd=project, timeout=60)
    assert checked.returncode == 1, checked.stderr
    (message,) = ava100(checked)
    assert "not a regular file" in message
    fixed = avalint_process("fix", *ONLY, path, cwd=project, timeout=60)
    assert fixed.returncode == 1 and b"not a regular file" in fixed.stdout + fixed.stderr
    info = avalint_process("info", path, cwd=project, timeout=60)
    assert info.returncode == 2 and b"not a regular file" in info.stderr
    assert b"Traceback" not in checked.stderr + fixed.stderr + info.stderr


def test_a_link_in_the_tree_to_a_fifo_in_the_tree_is_ava100(project):
    (project / "models").mkdir()
    os.mkfifo(project / "models" / "pipe")
    os.symlink("pipe", project / "models" / "model.ava")
    os.symlink("/dev/zero", project / "models" / "zero.ava")  # outside the tree: not even looked at
    for jobs in ("1", "2"):
        result = avalint_process(
            "check", *ONLY, "-j", jobs, "--output-format", "json", "models", cwd=project, timeout=60
        )
        assert result.returncode == 1, result.stderr
        assert [d["file"] for d in json.loads(result.stdout)] == [os.path.join("models", "model.ava")]
        assert "not a regular file (a FIFO)" in ava100(result)[0]


SWAP = """
import os, sys
from avalint.workspace.pipeline import check_sources
from avalint.cli.common import CommonOptions, resolve

run = resolve(CommonOptions(isolated=True, select=("AVA100", "AVA105")))
sources = run.sources(["models"])
for source in sources[1::2]:  # discovery saw regular files; FIFOs are there when they are read
    os.unlink(source.path)
    os.mkfifo(source.path)
for report in check_sources(run, sources, jobs=int(sys.argv[1])):
    print(report.file, *[d.code + ":" + d.message for d in report.diagnostics], sep="|")
"""


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_fifo_swapped_in_after_discovery_is_ava100_and_does_not_hang(project, jobs):
    import subprocess

    for index in range(4):
        (project / "models").mkdir(exist_ok=True)
        (project / "models" / f"m{index}.ava").write_bytes(clean())
    done = subprocess.run(
        [sys.executable, "-c", SWAP, jobs],
        cwd=project,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 4
    assert all(line.count("|") == 0 for line in lines[0::2])
    assert all("AVA100" in line and "not a regular file" in line for line in lines[1::2])


ARCHIVE_SWAP = """
import io, os, sys, tarfile, zipfile
from avalint.workspace.pipeline import check_sources
from avalint.cli.common import CommonOptions, resolve

def swap(path):
    os.unlink(path)
    os.mkfifo(path)

names = ["a.zip", "b.tar", "c.tar.gz"]
if sys.argv[2] == "listed":  # a FIFO swapped in once discovery saw a regular file, before it is listed
    real = os.path.isfile
    os.path.isfile = lambda path: real(path) and (swap(path) if path in names else None) is None
run = resolve(CommonOptions(isolated=True, select=("AVA100", "AVA105")))
sources = run.sources(names)
if sys.argv[2] == "read":  # listed as regular files; FIFOs are there when their members are read
    for name in names:
        swap(name)
for report in check_sources(run, sources, jobs=int(sys.argv[1])):
    print(report.file, *[d.code + ":" + d.message for d in report.diagnostics], sep="|")
"""


def archives(project, member: bytes) -> None:
    import tarfile
    import zipfile

    with zipfile.ZipFile(project / "a.zip", "w") as archive:
        archive.writestr("m.ava", member)
    info = tarfile.TarInfo("m.ava")
    info.size = len(member)
    with tarfile.open(project / "b.tar", "w") as plain, tarfile.open(project / "c.tar.gz", "w:gz") as packed:
        for tar in (plain, packed):
            tar.addfile(info, io.BytesIO(member))


@pytest.mark.parametrize("when", ["listed", "read"])
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_fifo_swapped_in_for_an_archive_is_ava100_and_does_not_hang(project, jobs, when):
    """An archive is opened once, as a regular file, and that descriptor is what tarfile or zipfile read."""
    import subprocess

    archives(project, clean())
    done = subprocess.run(
        [sys.executable, "-c", ARCHIVE_SWAP, jobs, when], cwd=project, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    shown = ["a.zip", "b.tar", "c.tar.gz"] if when == "listed" else ["a.zip!m.ava", "b.tar!m.ava", "c.tar.gz!m.ava"]
    lines = [line.split("|") for line in done.stdout.splitlines()]
    assert [line[0] for line in lines] == shown
    assert all(len(line) == 2 and line[1].startswith("AVA100:") for line in lines), lines
    assert all("not a regular file (a FIFO)" in line[1] for line in lines), lines


@pytest.mark.parametrize("special", ["fifo", "/dev/zero"])
def test_a_special_file_named_by_a_file_url_is_ava100_and_does_not_hang(project, special):
    path = special
    if special == "fifo":
        path = str(project / "pipe.ava")
        os.mkfifo(path)
    checked = avalint_process("check", *ONLY, "--output-format", "json", f"file://{path}", cwd=project, timeout=60)
    assert checked.returncode == 1, checked.stderr
    (message,) = ava100(checked)
    assert "not a regular file" in message


def test_standard_input_stays_a_stream(project):
    checked = avalint_process("check", *ONLY, "-", cwd=project, input=fixable(), timeout=60)
    assert checked.returncode == 1 and b"AVA105" in checked.stdout
    fixed = avalint_process("fix", *ONLY, "-", cwd=project, input=fixable(), timeout=60)
    assert fixed.returncode == 0 and fixed.stdout == clean()


# -- permissions: avalint judges the paths --------------------------------------------


@pytest.fixture
def unreadable(project, monkeypatch):
    """``secret.ava`` exists but cannot be read (emulated: the tests may run as root, who reads all)."""
    path = project / "secret.ava"
    path.write_bytes(clean())
    real_open, real_access = os.open, os.access

    def denied(name) -> bool:
        return isinstance(name, (str, os.PathLike)) and os.path.basename(os.fspath(name)) == "secret.ava"

    def fake_open(name, flags, *args, **kwargs):
        if denied(name):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(name))
        return real_open(name, flags, *args, **kwargs)

    def fake_access(name, mode, *args, **kwargs):
        return False if denied(name) and mode & os.R_OK else real_access(name, mode, *args, **kwargs)

    monkeypatch.setattr(os, "open", fake_open)
    monkeypatch.setattr(os, "access", fake_access)
    return path


def test_a_named_file_without_permission_is_ava100_not_a_usage_error(unreadable):
    checked = run("check", *ONLY, "--output-format", "json", "secret.ava")
    assert checked.exit_code == 1, checked.output
    assert "Permission denied" in ava100(checked)[0]
    fixed = run("fix", *ONLY, "secret.ava")
    assert fixed.exit_code == 1 and "Permission denied" in fixed.output
    info = run("info", "secret.ava")
    assert info.exit_code == 2 and "Permission denied" in info.stderr and "not readable" not in info.stderr


# -- --force-exclude and --stdin-filename ----------------------------------------------


@pytest.fixture
def excluding(project):
    (project / "avalint.toml").write_text('select = ["AVA105", "AVA202"]\nexclude = ["vendor/**"]\n')
    return project


def test_force_exclude_honours_the_stdin_filename_in_check(excluding):
    named = ("--stdin-filename", "vendor/model.ava", "-")
    assert run("check", *named, input=broken()).exit_code == 1, "exclude alone does not apply to named input"
    result = run("check", "--force-exclude", *named, input=broken())
    assert result.exit_code == 0 and "AVA202" not in result.output


def test_force_exclude_passes_excluded_stdin_through_fix(excluding):
    result = run("fix", "--force-exclude", "--stdin-filename", "vendor/model.ava", "-", input=fixable())
    assert result.exit_code == 0 and result.stdout_bytes == fixable()
    fixed = run("fix", "--force-exclude", "--stdin-filename", "models/model.ava", "-", input=fixable())
    assert fixed.exit_code == 0 and fixed.stdout_bytes == clean()

"""The same care wherever avalint opens a path: the baseline file, the API,
and the baseline it writes."""

from __future__ import annotations

import os
import subprocess
import sys

from tests.security.safety_helpers import avalint_process, broken, clean


def test_a_fifo_as_the_baseline_is_an_error_not_a_hang(project):
    os.mkfifo(project / "avalint-baseline.json")
    (project / "m.ava").write_bytes(clean())
    result = avalint_process("check", "--isolated", "--baseline", "avalint-baseline.json", "m.ava",
                             cwd=project, timeout=60)
    assert result.returncode == 2 and b"not a regular file" in result.stderr


def test_writing_the_baseline_never_follows_a_link_out_of_its_directory(project, tmp_path):
    victim = tmp_path / "created-outside.json"
    os.symlink(victim, project / "avalint-baseline.json")  # dangling: the baseline reads as empty
    (project / "m.ava").write_bytes(broken())
    result = avalint_process("check", "--isolated", "--write-baseline", "m.ava", cwd=project, timeout=60)
    assert result.returncode == 2 and b"outside" in result.stderr
    assert not victim.exists()


def test_the_api_refuses_a_fifo_without_blocking(project):
    os.mkfifo(project / "pipe.ava")
    code = (
        "import avalint, sys\n"
        "for call in (avalint.load, avalint.check, avalint.fix):\n"
        "    try:\n"
        "        call('pipe.ava')\n"
        "    except avalint.ReadError as error:\n"
        "        print(error.strerror)\n"
        "    else:\n"
        "        print('read')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=project, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 3 and all("not a regular file" in line for line in lines), done.stdout

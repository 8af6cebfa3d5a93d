"""A reader that goes away early (``avalint rules | head -1``) is not an avalint bug, and does not
change the exit status the run would have had."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.cli.cli_helpers import ENVIRONMENT, clean_bytes, end_id_bytes, write


def closed_pipe_status(*args, cwd) -> tuple[int, bytes]:
    """Run ``avalint ARGS`` with its standard output a pipe whose reader is already gone."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    try:
        process = subprocess.run(
            [sys.executable, "-m", "avalint", *args], cwd=cwd, stdout=write_end, stderr=subprocess.PIPE,
            env=environment, timeout=300,
        )
    finally:
        os.close(write_end)
    return process.returncode, process.stderr


@pytest.mark.slow
def test_rules_and_rule_keep_status_0(tmp_path):
    for args in (["rules"], ["rules", "--json"], ["rule", "AVA301"], ["rule", "AVA3"]):
        status, stderr = closed_pipe_status(*args, cwd=tmp_path)
        assert (status, stderr) == (0, b""), args


@pytest.mark.slow
def test_check_keeps_the_status_of_its_findings(tmp_path):
    write(tmp_path / "bad.ava", end_id_bytes())
    write(tmp_path / "good.ava", clean_bytes())
    for name, expected in (("bad.ava", 1), ("good.ava", 0)):
        for output_format in ("text", "concise", "json"):
            status, stderr = closed_pipe_status(
                "check", "--isolated", "--no-cache", "--output-format", output_format, name, cwd=tmp_path
            )
            assert (status, stderr) == (expected, b""), (name, output_format)


def test_info_keeps_status_0(tmp_path):
    write(tmp_path / "good.ava", clean_bytes())
    assert closed_pipe_status("info", "good.ava", cwd=tmp_path) == (0, b"")


def test_fix_keeps_the_status_of_what_it_would_change(tmp_path):
    write(tmp_path / "bad.ava", end_id_bytes())
    assert closed_pipe_status("fix", "--isolated", "--diff", "bad.ava", cwd=tmp_path)[0] == 1
    write(tmp_path / "cut.ava", end_id_bytes()[:60])  # refused: its findings remain, printed on stdout
    assert closed_pipe_status("fix", "--isolated", "cut.ava", cwd=tmp_path)[0] == 1

"""File names that are not UTF-8, or that carry terminal and bidirectional controls, in every report."""

from __future__ import annotations

import json
import os
import re
from urllib.parse import unquote_to_bytes

import pytest

from avalint.reporting.reporters import FORMATS
from tests.cli.cli_helpers import avalint, end_id_bytes

BAD_BYTES = b"bad\xff\xfe.ava"
CONTROLS = "esc\x1b[31mred\u202etxt.ava"


@pytest.fixture
def undecodable(tmp_path):
    path = tmp_path / os.fsdecode(BAD_BYTES)
    try:
        path.write_bytes(end_id_bytes())
    except (OSError, UnicodeError):
        pytest.skip("this file system does not take non-UTF-8 names")
    return path


@pytest.mark.slow
@pytest.mark.parametrize("output_format", sorted(FORMATS))
def test_a_name_that_is_not_utf8_is_reported_in_every_format(tmp_path, undecodable, output_format):
    args = ["check", "--isolated", "--no-cache", "--select", "AVA105", "--output-format", output_format]
    shown = avalint(*args, ".", cwd=tmp_path)
    assert shown.returncode == 1, shown.stderr
    written = avalint(*args, "-o", "report.out", ".", cwd=tmp_path)
    assert written.returncode == 1, written.stderr
    report = (tmp_path / "report.out").read_bytes()
    assert _untimed(report, output_format) == _untimed(shown.stdout, output_format)
    report.decode("utf-8")  # whatever the name, the report is valid UTF-8
    if output_format in ("text", "concise", "github"):
        assert b"bad\\xff\\xfe.ava" in report  # the name's bytes, escaped
    if output_format == "sarif":
        (result,) = json.loads(report)["runs"][0]["results"]
        uri = result["locations"][0]["physicalLocation"]["artifactLocation"]["uri"]
        assert unquote_to_bytes(uri) == BAD_BYTES  # lossless: the very bytes of the name


def _untimed(output: bytes, output_format: str):
    """The output without its invocation (command line, times), which differs from run to run."""
    if output_format == "report":
        return {key: value for key, value in json.loads(output).items() if key != "invocation"}
    if output_format == "sarif":
        document = json.loads(output)
        for run in document["runs"]:
            del run["invocations"]
        return document
    if output_format == "junit":  # the seconds each check took
        return re.sub(rb' time="[0-9.]+"', b"", output)
    return output


@pytest.mark.slow
def test_controls_in_a_name_never_reach_the_log(tmp_path):
    (tmp_path / CONTROLS).write_bytes(end_id_bytes())
    for output_format in ("text", "concise", "github"):
        result = avalint("check", "--isolated", "--no-cache", "--select", "AVA105", "--output-format", output_format,
                         ".", cwd=tmp_path)
        out = result.stdout.decode()
        assert "\x1b" not in out and "\u202e" not in out, output_format
        assert "esc\\x1b[31mred\\u202etxt.ava" in out, output_format
    info = avalint("info", CONTROLS, cwd=tmp_path).stdout.decode()
    assert "\x1b" not in info and "\u202e" not in info
    assert info.startswith("esc\\x1b[31mred\\u202etxt.ava: ")  # named as it is, not with the sequence stripped


def test_info_of_a_name_that_is_not_utf8(tmp_path, undecodable):
    result = avalint("info", undecodable.name, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(b"bad\\xff\\xfe.ava: ")

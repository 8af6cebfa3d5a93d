"""Hostile input through the whole ``check`` and ``fix`` paths (SPEC §7).

Corpus files damaged by Hypothesis (bit flips, 4-byte splices of extreme
values, cuts, inserted and deleted bytes) go through the real command: it never
raises, exits 0 or 1, and its JSON output is a list of complete diagnostics.
The same bytes through ``avalint.fix`` either come back verified or are refused.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import avalint
from avalint.cli import cli

CORPUS = Path(__file__).resolve().parent.parent.parent / "corpus"
SEEDS = [
    path.read_bytes()
    for folder in ("valid", "invalid")
    for path in sorted((CORPUS / folder).glob("*.ava"))
    if path.stat().st_size < 20_000
]
FIELDS = {"file", "code", "rule", "severity", "message", "offset", "length", "pointer", "fix"}
EXTREMES = [0x7FFFFFFF, -0x80000000, -1, 0, 1, 0x7F7FFFFF]


@st.composite
def damaged(draw) -> bytes:
    data = bytearray(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "splice", "cut", "insert", "delete"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif kind == "splice":
            data[at:at + 4] = struct.pack("<i", draw(st.sampled_from(EXTREMES)))
        elif kind == "cut":
            del data[at:]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 8))]
    return bytes(data)


@settings(max_examples=60)
@given(damaged())
def test_check_on_damaged_files_always_gives_valid_json(data):
    result = CliRunner().invoke(
        cli, ["check", "--isolated", "--no-cache", "--output-format", "json", "--select", "ALL", "-"], input=data
    )
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code in (0, 1), result.output
    diagnostics = json.loads(result.stdout)
    assert isinstance(diagnostics, list)
    for diagnostic in diagnostics:
        assert set(diagnostic) == FIELDS
        assert diagnostic["code"].startswith("AVA")
        assert diagnostic["pointer"] == "" or diagnostic["pointer"].startswith("/")
        if diagnostic["offset"] is not None:
            assert 0 <= diagnostic["offset"] <= len(data)


@settings(max_examples=40)
@given(damaged(), st.booleans())
def test_fix_on_damaged_files_is_verified_or_refused(data, unsafe):
    result = avalint.fix(data, unsafe=unsafe)
    if result.refused:
        assert result.data == data
        return
    again = avalint.fix(result.data, unsafe=unsafe)
    assert not again.refused
    assert again.data == result.data, "a second fix changed the bytes again"

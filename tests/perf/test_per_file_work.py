"""Work done per file by the command line, counted (never timed)."""

from __future__ import annotations

import os

from click.testing import CliRunner

import avalint
from avalint.cli import cli
from avalint.core import reading
from avalint.format import samples


def _counting_reads(monkeypatch) -> list[int]:
    sizes: list[int] = []
    real = os.read

    def read(fd: int, n: int) -> bytes:
        part = real(fd, n)
        sizes.append(len(part))
        return part

    monkeypatch.setattr(reading.os, "read", read)
    return sizes


def test_check_reads_a_file_in_one_call_without_joining_pieces(tmp_path, monkeypatch):
    data = avalint.dumps(samples.grid(40, 40))
    big = tmp_path / "padded.ava"
    big.write_bytes(data + bytes(2 * reading.CHUNK))  # larger than one chunk: AVA104 trailing data
    sizes = _counting_reads(monkeypatch)
    result = CliRunner().invoke(cli, ["check", "--isolated", "--no-cache", "-q", str(big)])
    assert result.exit_code in (0, 1), result.output
    assert big.stat().st_size in sizes  # one read of the whole file, not 1 MiB pieces joined


def test_a_short_first_read_still_gets_every_byte(tmp_path, monkeypatch):
    path = tmp_path / "f.bin"
    path.write_bytes(bytes(range(256)) * 40_000)
    real = os.read
    calls = []

    def short_first(fd: int, n: int) -> bytes:
        calls.append(n)
        return real(fd, min(n, 1000) if len(calls) == 1 else n)

    monkeypatch.setattr(reading.os, "read", short_first)
    data, _ = reading.read_regular(path)
    assert data == path.read_bytes()
    assert len(calls) > 2

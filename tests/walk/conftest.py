"""The walk tests (archives, links, URLs) use the command-line tests' helpers (``cli_helpers``); ``project``
and ``invoke`` are tests/conftest.py's."""

from __future__ import annotations

import sys
import zlib
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "cli"))


class _Counting:
    """A zlib decompressor that adds what it yields to ``total``."""

    def __init__(self, total: list[int], real, *args, **kwargs) -> None:
        self._total, self._real = total, real(*args, **kwargs)

    def decompress(self, data, max_length=0):
        out = self._real.decompress(data, max_length)
        self._total[0] += len(out)
        return out

    def flush(self, *args):
        out = self._real.flush(*args)
        self._total[0] += len(out)
        return out

    def __getattr__(self, name):
        return getattr(self._real, name)


@pytest.fixture
def inflated(monkeypatch) -> list[int]:
    """``[n]``: the bytes every zlib decompressor made in this process yielded (gzip's and zipfile's)."""
    total = [0]
    real = zlib.decompressobj
    monkeypatch.setattr(zlib, "decompressobj", lambda *a, **k: _Counting(total, real, *a, **k))
    return total

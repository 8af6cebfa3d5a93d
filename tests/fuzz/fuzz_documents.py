"""The fuzz target's other inputs: configuration files and baselines, as a repository may hold them.

``check_config(data)`` and ``check_baseline(data)`` raise ``AssertionError`` (or let
an avalint bug escape) unless reading ``data`` as that document ends in the
document or in the one error of its kind (``ConfigError``, ``BaselineError``)
naming the file, within bounded memory: a configuration's size and key depth are
bounded before it is parsed (issue 27, item 1), a baseline's nesting likewise
(item 8).
"""

from __future__ import annotations

import random
import tempfile
from pathlib import Path

from avalint.core.errors import ConfigError
from avalint.reporting import baseline
from avalint.reporting.baseline import BaselineError
from avalint.workspace.config import load_config

SEEDS = Path(__file__).resolve().parent / "seeds"


def seeds(kind: str) -> list[bytes]:
    """The seed documents of ``kind`` (configs, baselines), plus the hostile shapes built here."""
    found = [path.read_bytes() for path in sorted((SEEDS / kind).iterdir())]
    if kind == "configs":
        found += [b"severity" + b".a" * 20_000 + b' = "error"\n', b"x = " + b"[" * 5_000 + b"]" * 5_000 + b"\n"]
    else:
        found += [b'{"avalint-baseline": 1, "entries": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"]
    return found


def mutate(document: bytes, seed: int) -> bytes:
    """A few byte-level edits of ``document``: flips, deletions, repeats and splices of its own pieces."""
    rng = random.Random(seed)
    data = bytearray(document)
    for _ in range(rng.randrange(1, 6)):
        if not data:
            break
        at, kind = rng.randrange(len(data)), rng.randrange(4)
        if kind == 0:
            data[at] = rng.randrange(256)
        elif kind == 1:
            del data[at:at + rng.randrange(1, 16)]
        elif kind == 2:
            piece = data[at:at + rng.randrange(1, 32)]
            data[at:at] = piece * rng.randrange(1, 64)
        else:
            data.insert(at, rng.choice(b'[]{}."=,\n#\\'))
    return bytes(data)


def check_config(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder, "avalint.toml")
        path.write_bytes(data)
        try:
            load_config(path)
        except ConfigError as error:
            assert str(path) in str(error), f"a configuration error does not name its file: {error}"


def check_baseline(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder, "avalint-baseline.json")
        path.write_bytes(data)
        try:
            baseline.load(path, required=True)
        except BaselineError as error:
            assert str(path) in str(error), f"a baseline error does not name its file: {error}"

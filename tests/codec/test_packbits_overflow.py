"""The native kernels have no undefined behaviour at the edges of their arguments.

The extension is compiled here with signed-overflow checks that trap
(``-fsanitize=signed-integer-overflow -fsanitize-undefined-trap-on-error``:
no sanitizer runtime is needed), and the kernels are called directly with
arguments that avalint's own callers never pass (rle.py bounds them first).
A trapped overflow kills the child process with SIGILL.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2] / "avalint" / "format" / "codec" / "_packbits.c"
COMPILER = shutil.which(sysconfig.get_config_var("CC").split()[0] if sysconfig.get_config_var("CC") else "cc")

needs_compiler = pytest.mark.skipif(
    COMPILER is None,
    reason="no C compiler: the extension cannot be built here, so avalint runs on its Python fallback",
)

EDGE_CALLS = """
import sys
import _packbits as k
big = sys.maxsize
# No rows, or no width: nothing to encode, whatever the other dimension (item 25 of issue 8).
assert k.encode_rows(b"", big, 0) == b""
assert k.encode_rows(b"", 0, big) == b""
assert k.encoded_size(b"", big, 0) == 0
assert k.encoded_size(b"", 0, big) == 0
assert k.encode_rows(b"", big - 1, 0) == b""
for call in (lambda: k.scan(b"", big, 1), lambda: k.scan(b"\\x00", big, big // 4)):
    try:
        call()
    except (ValueError, MemoryError):
        pass
try:
    k.decode_rows(b"", big, 1, bytearray(1))
except ValueError:
    pass
print("ok")
"""


@pytest.fixture(scope="module")
def trapping_build(tmp_path_factory) -> Path:
    assert COMPILER is not None  # needs_compiler skips the tests otherwise
    assert SOURCE.is_file(), f"the extension's source moved: {SOURCE}"
    directory = tmp_path_factory.mktemp("packbits-ubsan")
    target = directory / f"_packbits{sysconfig.get_config_var('EXT_SUFFIX')}"
    subprocess.run(
        [
            COMPILER, "-shared", "-fPIC", "-O1",
            "-fsanitize=signed-integer-overflow", "-fsanitize-undefined-trap-on-error",
            f"-I{sysconfig.get_paths()['include']}", str(SOURCE), "-o", str(target),
        ],
        check=True, capture_output=True,
    )
    return directory


@needs_compiler
def test_kernels_do_not_overflow_at_extreme_dimensions(trapping_build):
    out = subprocess.run(
        [sys.executable, "-c", EDGE_CALLS], cwd=trapping_build, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, f"exit {out.returncode}: {out.stderr[-800:]}"
    assert out.stdout.strip() == "ok"

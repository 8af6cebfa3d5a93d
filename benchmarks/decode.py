"""Decode throughput only: the 250 000-patch file and the 64-texture file (``python benchmarks/decode.py``)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.__main__ import main  # noqa: E402

sys.exit(main(["decode", *sys.argv[1:]]))

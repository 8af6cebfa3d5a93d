"""The Python API page's example runs as written and does what it says (in a scratch directory holding a robot.ava)."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_the_api_example_runs(tmp_path):
    section = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    start = section.index("```python\n") + len("```python\n")
    example = section[start:section.index("```", start)]
    (tmp_path / "example.py").write_text(example)
    shutil.copy(ROOT / "corpus" / "invalid" / "AVA301_overrun_stream_packed.ava", tmp_path / "robot.ava")
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "square.ava").is_file() and "square.ava:0x" in done.stdout
    assert "out/robot.ava was not written" in done.stdout  # the avalint.Error branch

"""The examples of the documentation as data, and a sandbox to run them in.

A page's fenced blocks are read in order. ``sh`` and ``python`` blocks are
examples to run; a block right after ``<!-- file: NAME -->`` is written to NAME in
the sandbox before the examples after it run (a configuration the page shows);
a block right after ``<!-- output of: COMMAND -->`` is output (docs/generate.py
writes it); a block right after ``<!-- run by PATH -->`` is run by that test file,
which must read this page.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]
_FENCE = re.compile(
    r"^(?:<!-- (?P<kind>file|output of|run by):? (?P<arg>.+?) -->\n)?```(?P<lang>[\w-]*)\n(?P<code>.*?)^```$",
    re.M | re.S,
)
_CI = re.compile(r"<!-- ci:commands -->.*?<!-- /ci:commands -->", re.S)


@dataclass(frozen=True)
class Block:
    page: str
    line: int
    lang: str
    code: str
    kind: str | None = None  # "file", "output of", "run by" or None
    arg: str | None = None


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of a page, in order (the README's set-up commands left out: .ci/run runs them)."""
    text = page.read_text(encoding="utf-8")
    if page.name == "README.md":
        text = _CI.sub(lambda match: "\n" * match[0].count("\n"), text)
    name = page.relative_to(ROOT).as_posix() if page.is_relative_to(ROOT) else page.name
    found = []
    for match in _FENCE.finditer(text):
        line = text.count("\n", 0, match.start()) + 1
        found.append(Block(name, line, match["lang"], match["code"], match["kind"], match["arg"]))
    return found


def hand_written_pages() -> list[Path]:
    """README.md and the pages of docs/ that are written by hand (the generated ones are checked by regenerating)."""
    generate = load_generate()
    return generate.hand_written()


def load_generate() -> ModuleType:
    """docs/generate.py, a script beside the pages, as a module."""
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def commands(code: str) -> list[str]:
    """The commands of a shell block: comments and blank lines dropped, continued lines joined."""
    joined = code.replace("\\\n", " ")
    found = []
    for line in joined.splitlines():
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            found.append(stripped)
    return found


CORPUS = ROOT / "corpus"
# What the examples name, made from the corpus: a model with a safe fix, a tree of models, a cut file.
SANDBOX_FILES = {
    "robot.ava": CORPUS / "invalid" / "AVA301_overrun_stream_packed.ava",
    "hero.ava": CORPUS / "invalid" / "AVA211_edge_crack.ava",
    "models/robot.ava": CORPUS / "invalid" / "AVA301_overrun_stream_packed.ava",
    "models/crack.ava": CORPUS / "invalid" / "AVA211_edge_crack.ava",
    "models/end.ava": CORPUS / "invalid" / "AVA105_end_id_mismatch.ava",
    "mobile/hero.ava": CORPUS / "invalid" / "AVA211_edge_crack.ava",
    "desktop/hero.ava": CORPUS / "invalid" / "AVA211_edge_crack.ava",
}
GIT = {"GIT_AUTHOR_NAME": "a", "GIT_AUTHOR_EMAIL": "a@example.invalid",
       "GIT_COMMITTER_NAME": "a", "GIT_COMMITTER_EMAIL": "a@example.invalid"}


def sandbox(directory: Path) -> Path:
    """A git repository holding the files the examples name."""
    for name, source in SANDBOX_FILES.items():
        (directory / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(source, directory / name)
    damaged = sorted((CORPUS / "damaged").glob("*.ava"))
    shutil.copy(next(p for p in damaged if "cut" in p.name), directory / "cut.ava")
    subprocess.run(["git", "init", "-q"], cwd=directory, check=True)
    return directory

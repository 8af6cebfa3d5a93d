"""ruff's interface where its users reach for it: fix marks, caches, file lists, settings, hooks."""

from __future__ import annotations

import re
from pathlib import Path

from cli_helpers import ONLY, cut_bytes, end_id_bytes, write

ROOT = Path(__file__).resolve().parents[2]


def test_concise_marks_fixable_findings(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "cut.ava", cut_bytes())
    lines = invoke("check", "--isolated", "--output-format", "concise", "bad.ava", "cut.ava").stdout.splitlines()
    assert " AVA105 [error] [*] the end id" in lines[0]
    assert "[*]" not in lines[1] and " AVA104 [error] the vertex count" in lines[1]


def test_pre_commit_hooks_match_ava_in_any_case():
    import yaml

    hooks = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))
    for hook in hooks:
        pattern = re.compile(hook["files"])
        assert pattern.search("models/ROBOT.AVA") and pattern.search("a.Ava") and pattern.search("b.ava")
        assert not pattern.search("b.ava.orig")

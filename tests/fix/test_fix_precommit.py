"""The pre-commit hooks, for real: ``pre-commit try-repo`` installs this project and runs both hooks.

The working tree (tracked and untracked files, not ignored ones) is committed to
a scratch repository first, so the three runs share one revision and one hook
environment, and what is tested is the code on disk, committed or not.
pre-commit builds that environment with pip from the package index (numpy,
click, rich); this is the slow test of the suite, bounded by a generous timeout.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from avalint.format.encode import dumps
from tests.fix.fix_defects import boned_cube, end_id

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = 900  # seconds for one pre-commit run; the first builds the hook environment
GIT_IDENTITY = ["-c", "user.name=avalint tests", "-c", "user.email=tests@avalint.invalid", "-c", "commit.gpgsign=false"]


def git(*args, cwd: Path) -> str:
    done = subprocess.run(
        ["git", *GIT_IDENTITY, *args], cwd=cwd, capture_output=True, text=True, timeout=120, env=_git_env()
    )
    assert done.returncode == 0, f"git {' '.join(args)} failed: {done.stderr}"
    return done.stdout


def _git_env() -> dict:
    # A test run from inside a git hook must not act on the outer repository.
    return {key: value for key, value in os.environ.items() if not key.startswith("GIT_")}


def project_files() -> list[str]:
    if (ROOT / ".git").exists():
        listed = git("ls-files", "-z", "--cached", "--others", "--exclude-standard", cwd=ROOT)
        return [name for name in listed.split("\0") if name and (ROOT / name).is_file()]
    skip = {".git", "build", "dist", "__pycache__", ".pytest_cache", ".hypothesis"}
    return [
        str(path.relative_to(ROOT))
        for path in ROOT.rglob("*")
        if path.is_file()
        and not skip & set(path.relative_to(ROOT).parts)
        and not path.name.endswith((".so", ".pyc"))
        and not any(part.endswith(".egg-info") for part in path.relative_to(ROOT).parts)
    ]


def snapshot(destination: Path) -> Path:
    for name in project_files():
        target = destination / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    git("init", "-q", cwd=destination)
    git("add", "-A", cwd=destination)
    git("commit", "-q", "-m", "snapshot", cwd=destination)
    return destination


def pre_commit(hook: str, repo: Path, work: Path, home: Path, *files: str) -> subprocess.CompletedProcess:
    env = {**_git_env(), "PRE_COMMIT_HOME": str(home), "PRE_COMMIT_COLOR": "never", "NO_COLOR": "1"}
    return subprocess.run(
        [sys.executable, "-m", "pre_commit", "try-repo", str(repo), hook, "--files", *files],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=env,
    )


@pytest.mark.slow
def test_hooks_check_then_fix_then_pass(tmp_path):
    repo = snapshot(tmp_path / "avalint")
    work = tmp_path / "project"
    work.mkdir()
    git("init", "-q", cwd=work)
    (work / "models").mkdir()
    broken = work / "models" / "robot.ava"
    broken.write_bytes(end_id())  # AVA105, which the safe fix repairs
    git("add", "-A", cwd=work)
    home = tmp_path / "pre-commit-home"

    check = pre_commit("avalint-check", repo, work, home, "models/robot.ava")
    assert check.returncode == 1, check.stdout + check.stderr
    assert "Failed" in check.stdout and "AVA105" in check.stdout
    assert broken.read_bytes() == end_id()

    fix = pre_commit("avalint-fix", repo, work, home, "models/robot.ava")
    assert fix.returncode == 1, fix.stdout + fix.stderr
    assert "files were modified by this hook" in fix.stdout
    assert broken.read_bytes() == dumps(boned_cube())

    again = pre_commit("avalint-check", repo, work, home, "models/robot.ava")
    assert again.returncode == 0, again.stdout + again.stderr
    assert "Passed" in again.stdout

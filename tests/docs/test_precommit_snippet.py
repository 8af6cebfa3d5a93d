"""The pre-commit snippet of the docs works as written for someone who clones avalint.

The working tree is committed to a scratch repository and tagged with the
version (``v`` + ``avalint.__version__``), as the release is; the snippet of
docs/integrations.md (the README shows the same configuration) is written as a
project's ``.pre-commit-config.yaml`` with only the repository URL replaced by
that scratch repository's path, and ``pre-commit run --all-files`` runs it for
real: the fix hook repairs a broken file and stops the commit, the check hook
then passes. pre-commit builds its environment with pip, as a user's does.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from avalint import __version__
from tests.docs.snippets import ROOT

TIMEOUT = 900  # seconds for one pre-commit run; the first builds the hook environment
IDENTITY = ["-c", "user.name=avalint tests", "-c", "user.email=tests@avalint.invalid", "-c", "commit.gpgsign=false"]
URL = "https://example.invalid/avalint.git"


def _env() -> dict[str, str]:
    return {key: value for key, value in os.environ.items() if not key.startswith("GIT_")}


def git(*args: str, cwd: Path) -> str:
    done = subprocess.run(["git", *IDENTITY, *args], cwd=cwd, capture_output=True, text=True, timeout=120, env=_env())
    assert done.returncode == 0, f"git {' '.join(args)}: {done.stderr}"
    return done.stdout


def snippet(page: Path) -> str:
    text = page.read_text(encoding="utf-8")
    found = [block for block in re.findall(r"```yaml\n(.*?)```", text, re.S) if "avalint-check" in block]
    assert len(found) == 1, f"{page.name}: {len(found)} pre-commit snippets"
    return found[0]


def released_clone(destination: Path) -> Path:
    """The working tree as a repository whose HEAD carries the release tag."""
    listed = git("ls-files", "-z", "--cached", "--others", "--exclude-standard", cwd=ROOT)
    for name in filter(None, listed.split("\0")):
        if (ROOT / name).is_file():
            (destination / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, destination / name)
    git("init", "-q", cwd=destination)
    git("add", "-A", cwd=destination)
    git("commit", "-q", "-m", "release", cwd=destination)
    git("tag", f"v{__version__}", cwd=destination)
    return destination


def pre_commit(work: Path, home: Path) -> subprocess.CompletedProcess:
    env = {**_env(), "PRE_COMMIT_HOME": str(home), "PRE_COMMIT_COLOR": "never", "NO_COLOR": "1"}
    return subprocess.run([sys.executable, "-m", "pre_commit", "run", "--all-files"], cwd=work, capture_output=True,
                          text=True, timeout=TIMEOUT, env=env)


def test_the_readme_and_the_page_show_the_same_configuration_of_this_release():
    page, readme = snippet(ROOT / "docs" / "integrations.md"), snippet(ROOT / "README.md")
    assert yaml.safe_load(page) == yaml.safe_load(readme)
    assert yaml.safe_load(page)["repos"][0]["rev"] == f"v{__version__}"


@pytest.mark.slow
def test_the_snippet_runs_against_a_clone_of_the_release(tmp_path):
    clone = released_clone(tmp_path / "avalint")
    work = tmp_path / "project"
    (work / "models").mkdir(parents=True)
    broken = work / "models" / "robot.ava"
    shutil.copy(ROOT / "corpus" / "invalid" / "AVA105_end_id_mismatch.ava", broken)
    config = snippet(ROOT / "docs" / "integrations.md")
    assert URL in config
    (work / ".pre-commit-config.yaml").write_text(config.replace(URL, str(clone)), encoding="utf-8")
    git("init", "-q", cwd=work)
    git("add", "-A", cwd=work)
    home = tmp_path / "pre-commit-home"

    first = pre_commit(work, home)
    assert first.returncode == 1, first.stdout + first.stderr
    assert "files were modified by this hook" in first.stdout
    assert broken.read_bytes() != (ROOT / "corpus" / "invalid" / "AVA105_end_id_mismatch.ava").read_bytes()

    git("add", "-A", cwd=work)
    second = pre_commit(work, home)
    assert second.returncode == 0, second.stdout + second.stderr
    assert second.stdout.count("Passed") == 2

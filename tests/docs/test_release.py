"""A release a user can pin: the version in one place, and the changelog's latest section is that version, dated."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib

from avalint._version import __version__
from tests.docs.snippets import ROOT


def test_the_changelog_releases_this_version_with_a_date():
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    sections = re.findall(r"^## \[([^\]]+)\](?: - (\d{4}-\d{2}-\d{2}))?$", text, re.M)
    assert sections[0] == ("Unreleased", "")
    version, date = sections[1]
    assert version == __version__ and date, sections[1]


def test_the_version_is_written_once():
    listed = subprocess.run(["git", "ls-files", "-z", "*.py", "*.toml", "*.cfg", "*.yaml"], cwd=ROOT,
                            capture_output=True, text=True, check=True).stdout
    holding = [name for name in filter(None, listed.split("\0"))
               if (ROOT / name).is_file() and re.search(r"""__version__\s*=\s*["']""", (ROOT / name).read_text())]
    assert holding == ["avalint/_version.py"]
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert "version" in project["dynamic"] and "version" not in project


def test_the_command_line_says_this_version():
    done = subprocess.run([sys.executable, "-m", "avalint", "--version"], capture_output=True, text=True, check=True)
    assert done.stdout.strip().endswith(__version__)


def test_contributing_names_no_path_outside_the_repository():
    text = (ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8")
    assert not re.search(r"(?<![\w.`])/(work|home|tmp|root|usr|opt)/", text), "an absolute path outside the repository"

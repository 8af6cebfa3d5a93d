"""The site builds with ``mkdocs build --strict``: a broken link, a missing page or a bad reference fails."""

from __future__ import annotations

import subprocess
import sys

import pytest

from avalint.analysis import ruledocs
from tests.docs.snippets import ROOT


@pytest.mark.slow
def test_the_site_builds_strictly(tmp_path):
    # mkdocs comes with the test extra (through the docs extra); without it this fails, it never skips.
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT, capture_output=True, text=True, timeout=600, env={"NO_MKDOCS_2_WARNING": "1", "PATH": ""},
    )
    assert done.returncode == 0, done.stdout + done.stderr
    # The page is where SARIF's helpUri says it is: the documentation URL + RULE_PAGE.
    site = tmp_path / "site"
    rule_page = (site / ruledocs.RULE_PAGE.format(code="AVA301") / "index.html").read_text(encoding="utf-8")
    assert "<code>width</code>" in rule_page and "``" not in rule_page
    api = (tmp_path / "site" / "api" / "index.html").read_text(encoding="utf-8")
    assert 'id="avalint.check"' in api  # mkdocstrings rendered the docstrings

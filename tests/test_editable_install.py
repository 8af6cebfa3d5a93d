"""The README's editable install is visible to static tools: mypy on a user's script finds avalint's types."""

from __future__ import annotations

import shutil
import subprocess
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = """\
import avalint

found: list[avalint.Diagnostic] = avalint.check(b"AVA1")
wrong: str = avalint.check(b"")
"""


def _readme_install_command() -> list[str]:
    """The README's own editable install line, as the shell would split it."""
    import shlex

    for line in (ROOT / "README.md").read_text(encoding="utf-8").splitlines():
        if line.startswith("python -m pip install -e "):
            return shlex.split(line.split("&&")[0])
    raise AssertionError("the README has no `python -m pip install -e` line")


@pytest.mark.slow
def test_mypy_sees_the_package_after_the_readmes_editable_install(tmp_path):
    project = tmp_path / "avalint"
    shutil.copytree(ROOT, project, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "*.egg-info", "__pycache__", ".avalint_cache", ".mypy_cache", ".pytest_cache",
        ".hypothesis", "*.so",
    ))
    environment = tmp_path / "env"
    venv.create(environment, with_pip=True)
    python = environment / "bin" / "python"
    command = _readme_install_command()
    assert command[:2] == ["python", "-m"]
    install = subprocess.run([str(python), *command[1:]], cwd=project, capture_output=True, text=True, timeout=1200)
    assert install.returncode == 0, install.stderr[-2000:]
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / "use.py").write_text(SCRIPT, encoding="utf-8")
    checked = subprocess.run([str(python), "-m", "mypy", "use.py"], cwd=tmp_path / "user", capture_output=True,
                             text=True, timeout=600)
    assert "import-not-found" not in checked.stdout, checked.stdout
    # mypy read avalint's own annotations: the one wrong line, and only it, is reported.
    assert checked.stdout.count("error:") == 1 and "use.py:4: error: Incompatible types" in checked.stdout
    run = subprocess.run([str(python), "-c", "import avalint, avalint.rules; print(len(avalint.check(b'AVA1')))"],
                         cwd=tmp_path / "user", capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.strip().isdigit(), run.stderr

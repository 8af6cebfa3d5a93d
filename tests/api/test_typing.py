"""The package is typed for its users: installed (not editable) into a fresh
environment, ``py.typed`` ships with it and ``mypy --strict`` checks a user's
script against it, accepting correct use and catching wrong types."""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = 600

USER_SCRIPT = """\
import io

import avalint


def build() -> avalint.Model:
    square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    model = avalint.Model(vertices=square, patches=avalint.Patches([[0, 1, 2, 3]]))
    patch: avalint.Patch = model.patches[0]
    patch.attributes["roughness"] = 0.5
    model.bones.append(avalint.Bone(name="root", vertices=[0, 1, 2, 3]))
    return model


def report(data: bytes) -> list[str]:
    diagnostics: list[avalint.Diagnostic] = avalint.check(
        data, select=["AVA2", "AVA3"], ignore="AVA205", severity={"AVA206": "warning"}, edge_tolerance=1e-4, config=None
    )
    worst = max((d.severity for d in diagnostics), default=avalint.Severity.INFO)
    if worst >= avalint.Severity.WARNING:
        return [str(d) for d in diagnostics]
    return [d.to_dict()["code"] for d in diagnostics]


def main() -> None:
    model = build()
    data = avalint.dumps(model)
    avalint.dump(model, io.BytesIO())
    result: avalint.FixResult = avalint.fix(data, unsafe=False, color_range=(0.0, 1.0))
    applied: tuple[avalint.AppliedFix, ...] = result.applied
    anomalies: list[avalint.Anomaly] = avalint.loads(result.data).anomalies
    texture: avalint.Texture | None = model.patches[0].texture
    print(report(data), applied, anomalies, texture)
    try:
        avalint.load("robot.ava")
    except avalint.Error as error:
        print(error)
"""

WRONG_SCRIPT = """\
import avalint

avalint.fix(b"", unsafe="yes")
avalint.check(b"", edge_tolerance="small")
count: int = avalint.check(b"")
"""


def _install(tmp_path: Path) -> Path:
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy2(ROOT / name, source / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.pyc")
    shutil.copytree(ROOT / "avalint", source / "avalint", ignore=ignore)
    shutil.copytree(ROOT / "rules", source / "rules", ignore=ignore)
    environment = tmp_path / "env"
    venv.create(environment, with_pip=False)
    python = environment / "bin" / "python"
    # The environment sees this one's packages (pip, the build backend of the test extra, numpy), not
    # the interpreter's own, whose setuptools may be too old to build the package without isolation.
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    here = {sysconfig.get_paths()[key] for key in ("purelib", "platlib")}
    (Path(site) / "_test_environment.pth").write_text("".join(f"{path}\n" for path in sorted(here)))
    done = subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", str(source)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return python


def _mypy(python: Path, script: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--python-executable", str(python), str(script)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        cwd=script.parent,
    )


@pytest.mark.slow
def test_mypy_checks_a_user_script_against_the_installed_package(tmp_path):
    python = _install(tmp_path)
    located = subprocess.run(
        [str(python), "-c", "import avalint, pathlib; print(pathlib.Path(avalint.__file__).parent)"],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        cwd=tmp_path,
    )
    package = Path(located.stdout.strip())
    assert tmp_path / "env" in package.parents, located.stdout + located.stderr
    assert (package / "py.typed").is_file()

    good = tmp_path / "user.py"
    good.write_text(USER_SCRIPT)
    checked = _mypy(python, good)
    assert checked.returncode == 0, checked.stdout + checked.stderr

    wrong = tmp_path / "wrong.py"
    wrong.write_text(WRONG_SCRIPT)
    flagged = _mypy(python, wrong)
    assert flagged.returncode == 1, flagged.stdout + flagged.stderr
    lines = [line for line in flagged.stdout.splitlines() if ": error:" in line]
    assert [line.split(":")[1] for line in lines] == ["3", "4", "5"], flagged.stdout


def test_the_typed_rule_options_are_the_declared_ones():
    """``check(..., **options)`` is typed by ``avalint.api.RuleOptions``; the options are
    declared once in ``avalint.analysis.options``: a new option must be added to both."""
    from typing import get_type_hints

    from avalint.analysis.options import OPTIONS, Options
    from avalint.api import RuleOptions

    declared = get_type_hints(Options)
    assert get_type_hints(RuleOptions) == {option.attribute: declared[option.attribute] for option in OPTIONS.values()}

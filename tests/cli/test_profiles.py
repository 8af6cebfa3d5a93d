"""Configuration profiles (SPEC §5): [profiles.NAME] tables, `profile =`, `per-file-profiles`, `--profile`, strict."""

from __future__ import annotations

import json

import pytest

from avalint import dumps
from avalint.format import samples
from tests.cli.cli_helpers import avalint, write

GRID = dumps(samples.grid(5, 5))  # 36 vertices, an open sheet (AVA214 on its border)
CUBE = dumps(samples.cube())  # 8 vertices, closed: no finding by default


def _rigged() -> bytes:
    model = samples.cube()
    model.bones = samples.bones_covering(len(model.vertices), 2)
    return dumps(model)


RIGGED = _rigged()
TRAILING = RIGGED + b"tail"  # AVA106, a warning with an unsafe fix
ODD_TEXTURE = dumps(samples.with_textures(samples.cube(), {0: samples.gradient(3, 5)}))  # AVA604 when selected


def findings(result) -> list[dict]:
    assert result.exit_code in (0, 1), result.stderr
    return json.loads(result.stdout)


def budget_messages(result) -> list[str]:
    return [d["message"] for d in findings(result) if d["code"] == "AVA601"]


PYPROJECT = b"""[project]
name = "game"

[tool.avalint]
max-vertices = 1000

[tool.avalint.profiles.mobile]
max-vertices = 20

[tool.avalint.profiles.desktop]
max-vertices = 100000
"""


def test_a_profile_is_picked_with_the_option_and_its_limit_is_named(project, invoke):
    write(project / "pyproject.toml", PYPROJECT)
    write(project / "m.ava", GRID)
    assert budget_messages(invoke("check", "--output-format", "json", "m.ava")) == []
    result = invoke("check", "--profile", "mobile", "--output-format", "json", "m.ava")
    assert result.exit_code == 1
    [message] = budget_messages(result)
    assert "36 vertices" in message and "20" in message and "pyproject.toml, profile mobile" in message


def test_profiles_in_avalint_toml_and_profile_key(project, invoke):
    write(project / "avalint.toml", b'profile = "mobile"\n[profiles.mobile]\nmax-vertices = 30\n')
    write(project / "m.ava", GRID)
    [message] = budget_messages(invoke("check", "--output-format", "json", "m.ava"))
    assert "avalint.toml, profile mobile" in message


def test_per_file_profiles_pick_by_path(project, invoke):
    write(project / "pyproject.toml", PYPROJECT + b'\n[tool.avalint.per-file-profiles]\n"mobile/**" = "mobile"\n')
    write(project / "mobile" / "hero.ava", GRID)
    write(project / "desktop" / "hero.ava", GRID)
    result = invoke("check", "--output-format", "json", ".")
    flagged = {d["file"] for d in findings(result) if d["code"] == "AVA601"}
    assert flagged == {"mobile/hero.ava"}


PRECEDENCE = b"""max-vertices = 1000
profile = "chosen"
[per-file-profiles]
"late/**" = "per-file"
[profiles.chosen]
max-vertices = 35
[profiles.per-file]
max-vertices = 500
[profiles.command-line]
max-vertices = 30
"""


@pytest.mark.parametrize(
    ("path", "options", "limit"),
    [
        ("early/m.ava", (), "35"),  # base < profile =
        ("late/m.ava", (), None),  # profile = < per-file-profiles
        ("late/m.ava", ("--profile", "command-line"), "30"),  # per-file-profiles < --profile
        ("late/m.ava", ("--profile", "command-line", "--ignore", "AVA601"), None),  # --profile < flags
    ],
)
def test_precedence_base_profile_per_file_command_line_flags(project, invoke, path, options, limit):
    write(project / "avalint.toml", PRECEDENCE)
    write(project / path, GRID)
    messages = budget_messages(invoke("check", *options, "--output-format", "json", path))
    if limit is None:
        assert messages == []
    else:
        [message] = messages
        assert f"over the budget of {limit} " in message


def test_an_unknown_profile_is_exit_2_naming_the_profiles_that_exist(project, invoke):
    write(project / "pyproject.toml", PYPROJECT)
    write(project / "m.ava", GRID)
    result = invoke("check", "--profile", "mobil", "m.ava")
    assert result.exit_code == 2 and result.stdout == ""
    assert "mobil" in result.stderr and "mobile, desktop, strict (built in)" in result.stderr
    for bad in (b'profile = "tablet"\n', b'[per-file-profiles]\n"a/**" = "tablet"\n'):
        write(project / "avalint.toml", bad + b"[profiles.mobile]\nmax-bones = 4\n")
        result = invoke("check", "m.ava")
        assert result.exit_code == 2 and "tablet" in result.stderr and "avalint.toml" in result.stderr
        assert "mobile, strict (built in)" in result.stderr


@pytest.mark.parametrize(
    ("table", "key"),
    [
        (b'[profiles.a]\nprofile = "a"\n', "profiles.a.profile"),
        (b"[profiles.a.profiles.b]\nmax-bones = 1\n", "profiles.a.profiles"),
        (b"[profiles.a]\nmax-bones = -1\n", "profiles.a.max-bones"),
        (b"[profiles.a]\nmax-bone = 1\n", "profiles.a.max-bone"),
        (b'profiles = "a"\n', "profiles"),
        (b'per-file-profiles = ["a"]\n', "per-file-profiles"),
    ],
)
def test_bad_profile_tables_are_exit_2_naming_the_key(project, invoke, table, key):
    write(project / "avalint.toml", table)
    write(project / "m.ava", CUBE)
    result = invoke("check", "m.ava")
    assert result.exit_code == 2 and key in result.stderr and "avalint.toml" in result.stderr


def test_strict_selects_every_rule_then_the_configs_ignore_and_fails_on_warnings(project, invoke):
    write(project / "grid.ava", GRID)
    write(project / "odd.ava", ODD_TEXTURE)
    plain = invoke("check", "--output-format", "json", ".")
    assert plain.exit_code == 0 and {d["code"] for d in findings(plain)} <= {"AVA307"}
    strict = invoke("check", "--profile", "strict", "--output-format", "json", ".")
    assert strict.exit_code == 1
    assert {"AVA214", "AVA604"} <= {d["code"] for d in findings(strict)}
    write(project / "avalint.toml", b'ignore = ["AVA214"]\n')
    strict = invoke("check", "--profile", "strict", "--output-format", "json", ".")
    codes = {d["code"] for d in findings(strict)}
    assert "AVA604" in codes and "AVA214" not in codes


def test_strict_fails_on_a_warning(project, invoke):
    write(project / "t.ava", TRAILING)
    assert invoke("check", "t.ava").exit_code == 0  # AVA106 is a warning
    assert invoke("check", "--profile", "strict", "t.ava").exit_code == 1
    assert invoke("check", "--profile", "strict", "--fail-on", "error", "t.ava").exit_code == 0


def test_a_user_profile_named_strict_replaces_the_built_in_one(project, invoke):
    write(project / "avalint.toml", b'[profiles.strict]\nselect = ["AVA105"]\n')
    write(project / "grid.ava", GRID)
    result = invoke("check", "--profile", "strict", "--output-format", "json", "grid.ava")
    assert result.exit_code == 0 and findings(result) == []


def test_a_per_file_profile_sets_fail_on_for_its_files_only(project, invoke):
    write(project / "avalint.toml", b'[per-file-profiles]\n"release/**" = "strict"\n')
    write(project / "wip" / "t.ava", TRAILING)
    assert invoke("check", "wip").exit_code == 0
    write(project / "release" / "t.ava", TRAILING)
    assert invoke("check", ".").exit_code == 1


def test_fix_takes_the_profile(project, invoke):
    write(project / "avalint.toml", b"[profiles.repair]\nunsafe-fixes = true\n")
    write(project / "t.ava", TRAILING)
    assert invoke("fix", "--check", "t.ava").exit_code == 0  # dropping the tail is unsafe
    assert invoke("fix", "--profile", "repair", "--check", "t.ava").exit_code == 1
    assert invoke("fix", "--profile", "repair", "t.ava").exit_code == 0
    assert (project / "t.ava").read_bytes() == RIGGED


def test_profile_through_a_real_process(project):
    write(project / "pyproject.toml", PYPROJECT)
    write(project / "m.ava", GRID)
    result = avalint("check", "--profile", "mobile", "--output-format", "concise", "m.ava", cwd=project)
    assert result.returncode == 1 and b"AVA601" in result.stdout and b"profile mobile" in result.stdout


def test_the_documented_example_works_as_it_says(project, invoke):
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "docs" / "budgets.md").read_text()
    block = next(b for b in readme.split("```toml\n")[1:] if "[tool.avalint.profiles.mobile]" in b)
    write(project / "pyproject.toml", block.split("```")[0].encode())
    big = dumps(samples.grid(80, 80))  # 6561 vertices
    for folder in ("mobile", "shared", "desktop"):
        write(project / folder / "hero.ava", big)
    flagged = {d["file"] for d in findings(invoke("check", "--output-format", "json", ".")) if d["code"] == "AVA601"}
    assert flagged == {"mobile/hero.ava", "shared/hero.ava"}
    assert budget_messages(invoke("check", "--profile", "desktop", "--output-format", "json", "desktop")) == []

"""Hierarchical configuration (SPEC §5): each file is checked with the closest configuration file at
or above its own directory; --config and --isolated override that; the project root (cache,
baseline, run-wide keys) is found from the working directory."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from avalint import dumps
from avalint.format import samples
from tests.cli.cli_helpers import avalint, end_id_bytes, write

BAD = end_id_bytes()  # AVA105 at the end


def findings(result) -> list[tuple[str, str]]:
    assert result.exit_code in (0, 1), result.stderr
    return sorted((Path(d["file"]).as_posix(), d["code"]) for d in json.loads(result.stdout))


def nested(root: Path) -> Path:
    """proj/ ignores AVA105; proj/sub/ checks only AVA105; a file in each, and one in proj/models/."""
    proj = root / "proj"
    write(proj / "pyproject.toml", b'[tool.avalint]\nignore = ["AVA105"]\n')
    write(proj / "sub" / "avalint.toml", b'select = ["AVA105"]\n')
    for name in ("a.ava", "models/m.ava", "sub/b.ava", "sub/deeper/c.ava"):
        write(proj / name, BAD)
    return proj


def test_each_file_gets_the_closest_configuration(project, invoke, monkeypatch):
    proj = nested(project)
    expected = [("sub/b.ava", "AVA105"), ("sub/deeper/c.ava", "AVA105")]
    monkeypatch.chdir(proj)
    assert findings(invoke("check", "--output-format", "json", ".")) == expected
    monkeypatch.chdir(proj / "models")  # a file's own directory decides, not the working directory
    assert findings(invoke("check", "--output-format", "json", "../sub/b.ava")) == [("../sub/b.ava", "AVA105")]


def test_a_directory_named_from_outside_the_project_uses_its_configuration(project, invoke):
    nested(project)
    assert findings(invoke("check", "--output-format", "json", "proj/models")) == []
    assert findings(invoke("check", "--output-format", "json", "proj")) == [
        ("proj/sub/b.ava", "AVA105"), ("proj/sub/deeper/c.ava", "AVA105"),
    ]


def test_config_and_isolated_override_the_hierarchy(project, invoke):
    proj = nested(project)
    assert findings(invoke("check", "--output-format", "json", "--config", proj / "pyproject.toml", "proj")) == []
    isolated = findings(invoke("check", "--output-format", "json", "--isolated", "--select", "AVA105", "proj"))
    assert len(isolated) == 4


def test_per_file_ignores_are_relative_to_their_own_configuration(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA105"]\n')
    write(project / "game" / "avalint.toml",
          b'select = ["AVA105"]\nper-file-ignores = {"legacy/*.ava" = ["AVA105"]}\n')
    for name in ("legacy/x.ava", "game/legacy/x.ava", "game/new/x.ava"):
        write(project / name, BAD)
    assert findings(invoke("check", "--output-format", "json", ".")) == [
        ("game/new/x.ava", "AVA105"), ("legacy/x.ava", "AVA105"),
    ]


def test_a_nested_configuration_excludes_below_itself(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA105"]\n')
    write(project / "game" / "avalint.toml", b'select = ["AVA105"]\nexclude = ["generated"]\n')
    for name in ("generated/x.ava", "game/generated/x.ava", "game/build/x.ava"):
        write(project / name, BAD)
    # game/ replaces the default excludes (build) with its own; the top keeps the defaults
    listed = invoke("check", "--show-files", ".").stdout.split()
    assert sorted(Path(name).as_posix() for name in listed) == ["game/build/x.ava", "generated/x.ava"]
    listed = invoke("check", "--show-files", "game").stdout.split()
    assert sorted(Path(name).as_posix() for name in listed) == ["game/build/x.ava"]
    # --force-exclude tests a named file against its own directory's configuration
    named = ("generated/x.ava", "game/generated/x.ava", "game/build/x.ava")
    listed = invoke("check", "--show-files", "--force-exclude", *named).stdout.split()
    assert sorted(Path(name).as_posix() for name in listed) == ["game/build/x.ava", "generated/x.ava"]


def test_sibling_trees_in_one_run_and_the_cache_keep_each_budget_message_its_own_file(project, invoke):
    cube = dumps(samples.cube())
    for tree in ("a", "b"):
        write(project / tree / "avalint.toml", b'select = ["AVA601"]\nmax-vertices = 4\n')
        write(project / tree / "cube.ava", cube)
    for _attempt in range(2):  # the second run is served from the cache
        result = invoke("check", "--output-format", "json", "a", "b")
        messages = {Path(d["file"]).as_posix(): d["message"] for d in json.loads(result.stdout)}
        assert "a/avalint.toml" in messages["a/cube.ava"] and "b/avalint.toml" not in messages["a/cube.ava"]
        assert "b/avalint.toml" in messages["b/cube.ava"]
    assert (project / ".avalint_cache").is_dir()
    assert not (project / "a" / ".avalint_cache").exists() and not (project / "b" / ".avalint_cache").exists()


def test_the_baseline_and_the_cache_stay_at_the_project_root(project, invoke, monkeypatch):
    proj = nested(project)
    write(proj / "sub" / "avalint.toml", b'select = ["AVA105"]\nbaseline = "elsewhere.json"\n')
    monkeypatch.chdir(proj)
    result = invoke("check", "--write-baseline", ".")
    assert result.exit_code == 0, result.stderr
    entries = json.loads((proj / "avalint-baseline.json").read_text())["entries"]
    assert [entry["file"] for entry in entries] == ["sub/b.ava", "sub/deeper/c.ava"]
    assert not (proj / "sub" / "elsewhere.json").exists() and not (proj / "sub" / "avalint-baseline.json").exists()
    assert invoke("check", ".").exit_code == 0
    assert (proj / ".avalint_cache").is_dir() and not (proj / "sub" / ".avalint_cache").exists()
    write(proj / "sub" / "new.ava", BAD)
    result = invoke("check", "--output-format", "json", ".")
    assert result.exit_code == 1 and findings(result) == [("sub/new.ava", "AVA105")]


def test_show_settings_shows_the_configuration_of_the_file_named(project, invoke):
    nested(project)
    document = json.loads(invoke("check", "--show-settings", "--output-format", "json", "proj/sub/b.ava").stdout)
    assert document["configuration"]["value"] == str((project / "proj" / "sub" / "avalint.toml").resolve())
    assert document["select"] == {"value": ["AVA105"], "source": "proj/sub/avalint.toml"}
    assert document["project-root"]["value"] == str(project.resolve())
    document = json.loads(invoke("check", "--show-settings", "--output-format", "json", "proj/a.ava").stdout)
    assert "AVA105" not in document["select"]["value"]


def test_fail_on_comes_from_the_files_configuration(project, invoke):
    write(project / "strict" / "avalint.toml", b'select = ["AVA105"]\nseverity = {AVA105 = "warning"}\n'
                                                b'fail-on = "warning"\n')
    write(project / "lax" / "avalint.toml", b'select = ["AVA105"]\nseverity = {AVA105 = "warning"}\n')
    write(project / "lax" / "x.ava", BAD)
    assert invoke("check", "lax").exit_code == 0
    write(project / "strict" / "x.ava", BAD)
    assert invoke("check", "lax", "strict").exit_code == 1


def test_a_broken_nested_configuration_is_exit_2_naming_it(project):
    write(project / "avalint.toml", b'select = ["AVA105"]\n')
    write(project / "sub" / "avalint.toml", b'selcet = ["AVA105"]\n')
    write(project / "sub" / "x.ava", BAD)
    result = avalint("check", ".", cwd=project)
    assert result.returncode == 2
    assert "sub/avalint.toml: selcet: unknown key (did you mean 'select'?)" in result.stderr.decode()


# -- extend ------------------------------------------------------------------------------------


def settings(invoke, *args) -> dict:
    result = invoke("check", "--show-settings", "--output-format", "json", *args)
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


def test_extend_inherits_and_the_file_that_extends_wins(project, invoke):
    write(project / "base.toml", b'select = ["AVA1"]\nfail-on = "warning"\nmax-vertices = 4\nmax-bones = 9\n'
                                 b'severity = {AVA105 = "warning", AVA106 = "info"}\n')
    write(project / "game" / "avalint.toml", b'extend = "../base.toml"\nfail-on = "info"\nmax-bones = 3\n'
                                             b'extend-ignore = ["AVA106"]\nseverity = {AVA105 = "info"}\n')
    write(project / "game" / "x.ava", BAD)
    document = settings(invoke, "game/x.ava")
    assert document["fail-on"] == {"value": "info", "source": "game/avalint.toml"}
    assert document["max-vertices"] == {"value": "4", "source": "base.toml"}
    assert document["max-bones"] == {"value": "3", "source": "game/avalint.toml"}
    assert "AVA105" in document["select"]["value"] and "AVA106" not in document["select"]["value"]
    assert "AVA301" not in document["select"]["value"]
    assert document["severity"]["value"] == {"AVA105": "info", "AVA106": "info"}


def test_extend_lays_the_selection_of_the_file_extended_under_its_own(project, invoke):
    # in one layer the more specific ignore would win; the file's own select comes later and wins
    write(project / "base.toml", b'ignore = ["AVA105"]\n')
    write(project / "avalint.toml", b'extend = "base.toml"\nselect = ["AVA1"]\n')
    write(project / "x.ava", BAD)
    result = invoke("check", "--output-format", "json", "x.ava")
    assert findings(result) == [("x.ava", "AVA105")]


def test_paths_in_an_extended_file_are_relative_to_that_file(project, invoke):
    write(project / "shared" / "base.toml", b'select = ["AVA105"]\nbaseline = "accepted.json"\n'
                                            b'per-file-ignores = {"models/*.ava" = ["AVA105"]}\n')
    write(project / "avalint.toml", b'extend = "shared/base.toml"\n')
    for name in ("models/x.ava", "shared/models/x.ava"):
        write(project / name, BAD)
    assert findings(invoke("check", "--output-format", "json", ".")) == [("models/x.ava", "AVA105")]
    assert settings(invoke)["baseline"]["value"] == str((project / "shared" / "accepted.json").resolve())
    assert invoke("check", "--write-baseline", ".").exit_code == 0
    assert (project / "shared" / "accepted.json").is_file()


def test_extend_chains(project, invoke):
    write(project / "c.toml", b'max-vertices = 7\n')
    write(project / "b.toml", b'extend = "c.toml"\nmax-bones = 2\n')
    write(project / "pyproject.toml", b'[tool.avalint]\nextend = "b.toml"\n')
    document = settings(invoke)
    assert document["max-vertices"] == {"value": "7", "source": "c.toml"}
    assert document["max-bones"] == {"value": "2", "source": "b.toml"}


@pytest.mark.slow
def test_an_extend_cycle_or_a_missing_file_is_exit_2_naming_the_files(project):
    write(project / "x.ava", BAD)
    write(project / "a.toml", b'extend = "b.toml"\n')
    write(project / "b.toml", b'extend = "a.toml"\n')
    write(project / "avalint.toml", b'extend = "a.toml"\n')
    result = avalint("check", "x.ava", cwd=project)
    assert result.returncode == 2
    assert ("b.toml: extend: the files extend each other in a cycle: "
            "avalint.toml -> a.toml -> b.toml -> a.toml") in result.stderr.decode()
    write(project / "b.toml", b'extend = "gone.toml"\n')
    result = avalint("check", "x.ava", cwd=project)
    assert result.returncode == 2
    assert f"b.toml: extend: no such configuration file {(project / 'gone.toml').resolve()}" in result.stderr.decode()
    write(project / "avalint.toml", b'[profiles.p]\nextend = "a.toml"\n')
    result = avalint("check", "x.ava", cwd=project)
    assert result.returncode == 2 and b"profiles.p.extend: a profile cannot hold this key" in result.stderr


def test_fix_repairs_each_file_as_its_own_configuration_allows(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA105"]\n')
    write(project / "frozen" / "avalint.toml", b'select = ["AVA105"]\nunfixable = ["AVA105"]\n')
    write(project / "x.ava", BAD)
    write(project / "frozen" / "x.ava", BAD)
    result = invoke("fix", ".")
    assert result.exit_code == 1, result.output  # the frozen file's finding remains
    assert (project / "x.ava").read_bytes() != BAD and (project / "frozen" / "x.ava").read_bytes() == BAD


def test_the_report_names_each_files_configuration(project, invoke):
    import jsonschema

    from avalint.reporting.reporters.report import schema

    nested(project)
    document = json.loads(invoke("check", "--output-format", "report", "proj").stdout)
    jsonschema.validate(document, schema())
    used = {Path(file["path"]).as_posix(): file["configuration"] for file in document["files"]}
    assert used["proj/sub/b.ava"] == str((project / "proj" / "sub" / "avalint.toml").resolve())
    assert used["proj/a.ava"] == str((project / "proj" / "pyproject.toml").resolve())
    assert document["configuration"]["file"] is None  # the project's: none above the working directory


def test_the_profiles_of_an_extended_file_keep_their_globs_relative_to_it(project, invoke):
    write(project / "shared" / "base.toml", b'select = ["AVA105"]\n[profiles.legacy]\n'
                                            b'per-file-ignores = {"models/*.ava" = ["AVA105"]}\n')
    write(project / "avalint.toml", b'extend = "shared/base.toml"\nprofile = "legacy"\n')
    for name in ("models/x.ava", "shared/models/x.ava"):
        write(project / name, BAD)
    assert findings(invoke("check", "--output-format", "json", ".")) == [("models/x.ava", "AVA105")]

"""Hierarchical configuration (SPEC §5): each file is checked with the closest configuration file at
or above its own directory; --config and --isolated override that; the project root (cache,
baseline, run-wide keys) is found from the working directory."""

from __future__ import annotations

import json
from pathlib import Path

from cli_helpers import avalint, end_id_bytes, write

from avalint import dumps, samples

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

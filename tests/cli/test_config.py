"""Configuration files and rule selection (SPEC §5): which file wins, what each key does, every error."""

from __future__ import annotations

import json
import os

import pytest

from avalint.analysis.options import OPTIONS
from avalint.analysis.registry import rules
from avalint.cli.common import CommonOptions, Failure, resolve
from avalint.workspace.config import Selection, glob_matches, select_rules
from tests.cli.cli_helpers import avalint, clean_bytes, end_id_bytes, write


def codes(result) -> list[str]:
    return [d["code"] for d in json.loads(result.stdout)]


# -- selection, ruff-style ------------------------------------------------------------------


CATALOG = ("AVA100", "AVA105", "AVA106", "AVA211", "AVA214", "AVA301", "AVA302", "AVA307")
DEFAULTS = frozenset(CATALOG) - {"AVA214"}


@pytest.mark.parametrize(
    ("layers", "expected"),
    [
        ([], DEFAULTS),
        ([Selection(select=("AVA3",))], {"AVA301", "AVA302", "AVA307"}),
        ([Selection(select=("AVA30",), ignore=("AVA307",))], {"AVA301", "AVA302"}),
        ([Selection(extend_select=("AVA214",))], DEFAULTS | {"AVA214"}),
        ([Selection(ignore=("AVA1",))], DEFAULTS - {"AVA100", "AVA105", "AVA106"}),
        ([Selection(select=("ALL",))], set(CATALOG)),
        # within one layer the more specific selector wins; a tie goes to ignore
        ([Selection(select=("AVA301",), ignore=("AVA3",))], {"AVA301"}),
        ([Selection(select=("AVA3",), ignore=("AVA3",))], set()),
        # a later layer (the command line) replaces with select, adds with extend-select
        ([Selection(ignore=("AVA105",)), Selection(select=("AVA105",))], {"AVA105"}),
        ([Selection(ignore=("AVA105",)), Selection(extend_select=("AVA105",))], DEFAULTS),
        ([Selection(select=("AVA1",)), Selection(ignore=("AVA106",))], {"AVA100", "AVA105"}),
    ],
)
def test_selection_layers(layers, expected):
    assert select_rules(layers, DEFAULTS, CATALOG) == frozenset(expected)


def test_defaults_are_the_default_enabled_rules(project):
    run = resolve(CommonOptions(isolated=True))
    assert run.selected == {code for code, entry in rules().items() if entry.rule.default_enabled}
    assert resolve(CommonOptions(isolated=True, select=("ALL",))).selected == set(rules())


def test_lowercase_and_comma_lists_on_the_command_line(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", "--isolated", "--select", "ava100, ava105", "--output-format", "json", "bad.ava")
    assert codes(result) == ["AVA105"]


# -- which file wins --------------------------------------------------------------------------


def test_closest_config_above_the_files_directory_wins(project, monkeypatch, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA105"]\n')
    inner = project / "a" / "b"
    inner.mkdir(parents=True)
    write(project / "a" / "avalint.toml", b'select = ["AVA100"]\n')
    # a pyproject.toml without [tool.avalint] does not count
    write(inner / "pyproject.toml", b'[project]\nname = "x"\n')
    write(inner / "bad.ava", end_id_bytes())

    monkeypatch.chdir(inner)
    assert invoke("check", "--output-format", "json", "bad.ava").exit_code == 0
    # SPEC §5: a file's own directory decides, wherever the run starts
    assert codes(invoke("check", "--output-format", "json", "../../bad.ava")) == ["AVA105"]
    monkeypatch.chdir(project)
    assert codes(invoke("check", "--output-format", "json", "bad.ava")) == ["AVA105"]


def test_dot_avalint_toml_comes_before_the_others_in_one_directory(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA100"]\n')
    write(project / "avalint.toml", b'select = ["AVA100"]\n')
    write(project / ".avalint.toml", b'select = ["AVA105"]\n')
    assert codes(invoke("check", "--output-format", "json", "bad.ava")) == ["AVA105"]


def test_isolated_uses_no_file_and_config_names_one(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", b'ignore = ["AVA105"]\n')
    write(project / "other" / "strict.toml", b'select = ["AVA105"]\n')
    assert invoke("check", "--output-format", "json", "bad.ava").exit_code == 0
    assert codes(invoke("check", "--isolated", "--output-format", "json", "bad.ava")) == ["AVA105"]
    result = invoke("check", "--config", "other/strict.toml", "--output-format", "json", "bad.ava")
    assert codes(result) == ["AVA105"]
    both = invoke("check", "--isolated", "--config", "other/strict.toml", "bad.ava")
    assert both.exit_code == 2


def test_config_path_must_exist_and_a_pyproject_needs_the_table(project, invoke):
    assert invoke("check", "--config", "nope.toml", ".").exit_code == 2
    write(project / "sub" / "pyproject.toml", b'[project]\nname = "x"\n')
    result = invoke("check", "--config", "sub/pyproject.toml", ".")
    assert result.exit_code == 2
    assert "tool.avalint" in result.stderr


def test_command_line_overrides_the_file(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", b'select = ["AVA100"]\nfail-on = "info"\n')
    assert invoke("check", "--output-format", "json", "bad.ava").exit_code == 0
    assert codes(invoke("check", "--extend-select", "AVA105", "--output-format", "json", "bad.ava")) == ["AVA105"]
    write(project / "avalint.toml", b'select = ["AVA105"]\nseverity = { AVA105 = "warning" }\nfail-on = "warning"\n')
    assert invoke("check", "bad.ava").exit_code == 1
    assert invoke("check", "--fail-on", "error", "bad.ava").exit_code == 0


# -- what the keys do ---------------------------------------------------------------------------


def test_per_file_ignores(project, invoke):
    write(project / "legacy" / "old.ava", end_id_bytes())
    write(project / "legacy" / "deep" / "older.ava", end_id_bytes())
    write(project / "new.ava", end_id_bytes())
    write(project / "avalint.toml", b'select = ["AVA105"]\n[per-file-ignores]\n"legacy/*.ava" = ["AVA1"]\n')
    result = invoke("check", "--output-format", "json", ".")
    assert sorted(d["file"] for d in json.loads(result.stdout)) == [
        os.path.join("legacy", "deep", "older.ava"),  # * stays within one directory
        "new.ava",
    ]


def test_per_file_ignores_relative_to_the_config_file_and_for_stdin(project, monkeypatch, invoke):
    write(
        project / "pyproject.toml",
        b'[tool.avalint]\nselect = ["AVA105"]\n[tool.avalint.per-file-ignores]\n"**/skip-*.ava" = ["ALL"]\n',
    )
    write(project / "models" / "skip-me.ava", end_id_bytes())
    write(project / "models" / "keep.ava", end_id_bytes())
    monkeypatch.chdir(project / "models")
    result = invoke("check", "--output-format", "json", ".")
    assert [d["file"] for d in json.loads(result.stdout)] == ["keep.ava"]
    piped = invoke("check", "--output-format", "json", "--stdin-filename", "skip-x.ava", "-", input=end_id_bytes())
    assert piped.exit_code == 0


def test_exclude_prunes_the_walk_but_not_named_files(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA105"]\nexclude = ["build", "*.tmp.ava"]\n')
    write(project / "build" / "out.ava", end_id_bytes())
    write(project / "src" / "build" / "gen.ava", end_id_bytes())
    write(project / "src" / "scratch.tmp.ava", end_id_bytes())
    write(project / "src" / "model.ava", end_id_bytes())
    result = invoke("check", "--output-format", "json", ".")
    assert [d["file"] for d in json.loads(result.stdout)] == [os.path.join("src", "model.ava")]
    named = invoke("check", "--output-format", "json", "build/out.ava", "src/build")
    assert sorted(d["file"] for d in json.loads(named.stdout)) == [
        os.path.join("build", "out.ava"),
        os.path.join("src", "build", "gen.ava"),
    ]


def test_force_exclude_applies_exclude_to_named_files_too(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA105"]\nexclude = ["build", "*.tmp.ava"]\n')
    write(project / "build" / "out.ava", end_id_bytes())
    write(project / "src" / "scratch.tmp.ava", end_id_bytes())
    write(project / "src" / "model.ava", end_id_bytes())
    named = ("build/out.ava", "src/scratch.tmp.ava", "src/model.ava")
    result = invoke("check", "--force-exclude", "--output-format", "json", *named)
    assert [d["file"] for d in json.loads(result.stdout)] == [os.path.join("src", "model.ava")]
    fixed = invoke("fix", "--force-exclude", *named)
    assert fixed.exit_code == 0
    assert (project / "build" / "out.ava").read_bytes() == end_id_bytes()  # excluded: left as it was
    assert (project / "src" / "model.ava").read_bytes() != end_id_bytes()


def test_rule_options_and_unsafe_fixes_reach_the_run(project):
    write(
        project / "avalint.toml",
        b"edge-tolerance = 0.001\ncoincident-tolerance = 0\ncolor-range = [0, 255]\n"
        b"max-texture-pixels = 4096\nunsafe-fixes = true\n",
    )
    run = resolve(CommonOptions())
    assert run.options.edge_tolerance == 0.001
    assert run.options.coincident_tolerance == 0.0
    assert run.options.color_range == (0.0, 255.0)
    assert run.options.max_texture_pixels == 4096
    assert run.unsafe_fixes is True
    assert resolve(CommonOptions(unsafe_fixes=False)).unsafe_fixes is False
    settings = run.settings_for(run.sources(["x.ava"])[0])
    assert settings.options is run.options and settings.selected == run.selected


def test_rule_options_reach_the_rules_through_the_command(project, invoke, monkeypatch):
    import avalint.rules.end_id_mismatch as module

    seen = []
    monkeypatch.setattr(module, "check", lambda ctx: seen.append(ctx.options) or ())
    write(project / "bad.ava", end_id_bytes())  # AVA105 recorded: its check runs
    write(project / "avalint.toml", b'select = ["AVA105"]\nmax-texture-pixels = 63\ncolor-range = [-1, 2]\n')
    assert invoke("check", "bad.ava").exit_code == 0  # the patched check reports nothing
    assert [(o.max_texture_pixels, o.color_range) for o in seen] == [(63, (-1.0, 2.0))]


# -- errors: exit 2, naming the key and the file ----------------------------------------------


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ('selct = ["AVA105"]', "selct"),
        ('select = ["AVA999"]', "select"),
        ('select = "AVA105"', "select"),
        ('ignore = ["E501"]', "ignore"),
        ("extend-select = [1]", "extend-select"),
        ('fail-on = "fatal"', "fail-on"),
        ("unsafe-fixes = 1", "unsafe-fixes"),
        ('exclude = "build"', "exclude"),
        ('edge-tolerance = "small"', "edge-tolerance"),
        ("edge-tolerance = -1.0", "edge-tolerance"),
        ("coincident-tolerance = nan", "coincident-tolerance"),
        ("color-range = [1.0, 0.0]", "color-range"),
        ("color-range = [0.0]", "color-range"),
        ("max-texture-pixels = 0", "max-texture-pixels"),
        ("max-texture-pixels = 1.5", "max-texture-pixels"),
        ("max-texture-pixels = true", "max-texture-pixels"),
        ('severity = { AVA105 = "fatal" }', "severity.AVA105"),
        ('severity = { AVA999 = "info" }', "severity.AVA999"),
        ('severity = "info"', "severity"),
        ('per-file-ignores = { "a/*.ava" = ["AVA999"] }', 'per-file-ignores."a/*.ava"'),
        ('per-file-ignores = ["AVA105"]', "per-file-ignores"),
    ],
)
def test_bad_config_exits_2_naming_key_and_file(project, invoke, text, key):
    write(project / "good.ava", clean_bytes())
    write(project / "avalint.toml", text.encode() + b"\n")
    result = invoke("check", "good.ava")
    assert result.exit_code == 2
    assert result.stdout == ""
    assert str(project / "avalint.toml") in result.stderr
    assert key in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("key", sorted(OPTIONS))
def test_every_declared_option_is_a_checked_config_key(project, invoke, key):
    # The keys and their checks come from the declarations (avalint.analysis.options): a
    # string is no option's value, and the default written back is accepted.
    write(project / "good.ava", clean_bytes())
    write(project / "avalint.toml", f'{key} = "some text"\n'.encode())
    result = invoke("check", "good.ava")
    assert result.exit_code == 2 and key in result.stderr and "unknown key" not in result.stderr
    default = OPTIONS[key].default
    if default is not None:
        value = json.dumps(list(default) if isinstance(default, tuple) else default)
        write(project / "avalint.toml", f"{key} = {value}\n".encode())
        assert invoke("check", "good.ava").exit_code == 0


def test_bad_pyproject_key_is_named_with_its_table(project, invoke):
    write(project / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA105"]\nbogus = 1\n')
    result = invoke("check", ".")
    assert result.exit_code == 2
    assert "tool.avalint.bogus" in result.stderr and "pyproject.toml" in result.stderr


def test_invalid_toml_exits_2_through_a_real_process(project):
    write(project / ".avalint.toml", b"select = [\n")
    result = avalint("check", ".", cwd=project)
    assert result.returncode == 2
    assert b".avalint.toml" in result.stderr and b"TOML" in result.stderr


def test_resolve_raises_failure(project):
    with pytest.raises(Failure, match="AVA9"):
        resolve(CommonOptions(isolated=True, extend_select=("AVA9",)))


@pytest.mark.parametrize(
    ("pattern", "path", "matches"),
    [
        ("build", "build/x.ava", True),
        ("build", "src/build/x.ava", True),
        ("build", "builder/x.ava", False),
        ("legacy/*.ava", "legacy/x.ava", True),
        ("legacy/*.ava", "legacy/s/x.ava", False),
        ("legacy/**/*.ava", "legacy/s/t/x.ava", True),
        ("legacy/**/*.ava", "legacy/x.ava", True),
        ("**/gen", "a/b/gen/x.ava", True),
        ("/top", "top/x.ava", True),
        ("/top", "a/top/x.ava", False),
        ("[!a]*.ava", "b.ava", True),
        ("[!a]*.ava", "a.ava", False),
        ("m?.ava", "m1.ava", True),
    ],
)
def test_glob_matches(pattern, path, matches):
    assert glob_matches(pattern, path) is matches


# -- user-named files are opened safely ---------------------------------------------------


@pytest.mark.parametrize(("kind", "words"), [("fifo", "a FIFO"), ("device", "a character device")])
def test_a_config_that_is_not_a_regular_file_is_exit_2_naming_it(project, kind, words):
    write(project / "bad.ava", end_id_bytes())
    target = project / "config.toml" if kind == "fifo" else "/dev/zero"
    if kind == "fifo":
        os.mkfifo(target)  # nobody writes it: reading it would wait for ever
    result = avalint("check", "--config", target, "bad.ava", cwd=project)
    assert result.returncode == 2, result.stderr
    assert f"{target}: cannot read the configuration: not a regular file ({words})" in result.stderr.decode()


def test_a_fifo_named_like_a_configuration_file_is_an_error_not_skipped(project):
    write(project / "bad.ava", end_id_bytes())
    os.mkfifo(project / ".avalint.toml")
    write(project / "avalint.toml", b'ignore = ["AVA105"]\n')
    result = avalint("check", "bad.ava", cwd=project)
    assert result.returncode == 2
    assert "not a regular file (a FIFO)" in result.stderr.decode()


def test_files_from_a_device_is_refused_and_a_pipe_is_read(project):
    write(project / "bad.ava", end_id_bytes())
    result = avalint("check", "--isolated", "--select", "AVA105", "--files-from", "/dev/zero", cwd=project)
    assert result.returncode == 2 and b"not a regular file (a character device)" in result.stderr
    os.mkfifo(project / "list")
    import subprocess
    import sys

    writer = subprocess.Popen([sys.executable, "-c", "open('list', 'w').write('bad.ava\\n')"], cwd=project)
    try:
        result = avalint("check", "--isolated", "--select", "AVA105", "--files-from", "list",
                         "--output-format", "json", cwd=project)
    finally:
        writer.wait(timeout=60)
    assert result.returncode == 1 and codes(result) == ["AVA105"]


def test_show_settings_names_a_profile_given_on_the_command_line_as_such(project, invoke):
    write(project / "x.ava", end_id_bytes())
    write(project / "avalint.toml", b'[profiles.mobile]\nmax-vertices = 10\n')
    rows = json.loads(invoke("check", "--show-settings", "--output-format", "json", "--profile", "mobile", "x.ava")
                      .stdout)
    assert rows["profile"] == {"value": ["mobile"], "source": "command line"}
    write(project / "avalint.toml", b'profile = "mobile"\n[profiles.mobile]\nmax-vertices = 10\n')
    rows = json.loads(invoke("check", "--show-settings", "--output-format", "json", "--profile", "strict", "x.ava")
                      .stdout)
    assert rows["profile"] == {"value": ["mobile", "strict"], "source": "avalint.toml, command line"}
    rows = json.loads(invoke("check", "--show-settings", "--output-format", "json", "x.ava").stdout)
    assert rows["profile"] == {"value": ["mobile"], "source": "avalint.toml"}

"""Each setting declared once (avalint.workspace.settings), one resolver for the command line and the API,
globs inherited through `extend`, `--show-settings`, the new flags and `--config "KEY = VALUE"`."""

from __future__ import annotations

import inspect
import json

import pytest

import avalint as api
from avalint import dumps
from avalint.format import samples
from avalint.workspace import config as config_module
from avalint.workspace.settings import FILE, RUN, SETTINGS, flagged, reference_markdown
from tests.cli.cli_helpers import avalint, end_id_bytes, write

CUBE = dumps(samples.cube())  # 8 vertices, no finding by default


def rows(result) -> dict:
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


# -- one declaration, the rest derived ---------------------------------------------------


def test_the_parser_accepts_exactly_the_declared_keys():
    assert set(config_module.KEY_PARSERS) | set(config_module.NOT_IN_PROFILES) == set(SETTINGS)
    assert all(config_module.KEY_PARSERS[key] is SETTINGS[key].parse for key in config_module.KEY_PARSERS)


def test_every_declared_key_fills_a_config_field():
    fields = set(config_module.Config.__dataclass_fields__)
    for setting in SETTINGS.values():
        if setting.key in config_module.OPTIONS or setting.key in ("extend", "profiles", "per-file-profiles"):
            continue
        assert setting.attribute in fields | {"select", "extend_select", "ignore"}, setting.key


def test_every_declared_flag_is_an_option_of_check():
    from avalint.cli.check import check

    options = {name for parameter in check.params for name in parameter.opts + parameter.secondary_opts}
    for setting in flagged():
        assert setting.flag is not None and setting.flag.name in options, setting.key
    assert {"--fixable", "--unfixable", "--extend-fixable", "--max-findings"} <= options


def test_every_declared_shared_flag_is_a_common_option():
    from avalint.cli.common import CommonOptions

    fields = set(CommonOptions.__dataclass_fields__)
    assert {setting.attribute for setting in flagged(shared=True)} <= fields


def test_show_settings_has_a_row_for_every_declared_setting(project, invoke):
    document = rows(invoke("check", "--show-settings", "--output-format", "json"))
    assert set(SETTINGS) <= set(document)
    assert {"fixable", "timeout", "html-thumbnails", "max-findings"} <= set(document)


def test_the_api_keywords_are_the_declared_ones():
    declared = {setting.api for setting in SETTINGS.values() if setting.api is not None}
    from avalint.api import RuleOptions

    rule_options = set(RuleOptions.__annotations__)
    for function in (api.check, api.fix):
        parameters = set(inspect.signature(function).parameters)
        keywords = parameters | rule_options
        assert declared <= keywords, declared - keywords
        assert {p for p in parameters if p in {"select", "ignore", "extend_select", "severity"}} <= declared


def test_the_reference_documents_every_setting_with_its_scope_and_flag():
    rows = {line.split(" | ")[0][2:].strip("`"): line for line in reference_markdown().splitlines()[2:]}
    assert list(rows) == list(SETTINGS)
    for setting in SETTINGS.values():
        row = rows[setting.key]
        assert setting.help.replace("|", "\\|") in row and setting.type.replace("|", "\\|") in row
        assert ("run-wide" if setting.scope == RUN else "per file") in row
        if setting.flag is not None:
            assert f"`{setting.flag.name}`" in row
    assert {setting.scope for setting in SETTINGS.values()} == {RUN, FILE}


# -- one resolver ---------------------------------------------------------------------


def test_the_api_lays_profiles_over_the_configuration_as_the_command_line_does(project, invoke):
    write(project / "cube.ava", CUBE)
    write(project / "avalint.toml", b'profile = "tight"\n\n[profiles.tight]\nmax-vertices = 4\n')
    from_api = [d.code for d in api.check("cube.ava", config=True)]
    from_cli = [d["code"] for d in json.loads(invoke("check", "--output-format", "json", "cube.ava").stdout)]
    assert from_api == from_cli == ["AVA601"]


def test_the_api_keeps_the_selection_of_an_extended_file(project):
    write(project / "game" / "cube.ava", end_id_bytes())
    write(project / "pyproject.toml", b'[tool.avalint]\nignore = ["AVA105"]\n')
    write(project / "game" / "avalint.toml", b'extend = "../pyproject.toml"\n')
    assert [d.code for d in api.check("game/cube.ava", config=True)] == []
    assert [d.code for d in api.check("game/cube.ava")] == ["AVA105"]


# -- extend: globs anchored where they are declared -------------------------------------


def _extended_project(project):
    write(project / "cfg" / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA1"]\n'
                                              b'extend-exclude = ["game/skeleton.ava"]\n'
                                              b'per-file-ignores = {"game/bad.ava" = ["AVA105"]}\n')
    write(project / "cfg" / "game" / "avalint.toml", b'extend = "../pyproject.toml"\n')
    write(project / "cfg" / "game" / "skeleton.ava", end_id_bytes())
    write(project / "cfg" / "game" / "bad.ava", end_id_bytes())
    write(project / "cfg" / "game" / "other.ava", end_id_bytes())


def test_inherited_globs_are_matched_from_the_file_that_declared_them(project, invoke, monkeypatch):
    _extended_project(project)
    monkeypatch.chdir(project / "cfg")
    assert invoke("check", "--show-files", ".").stdout.split() == ["game/bad.ava", "game/other.ava"]
    result = invoke("check", "--output-format", "json", ".")
    assert [(d["file"], d["code"]) for d in json.loads(result.stdout)] == [("game/other.ava", "AVA105")]
    monkeypatch.chdir(project / "cfg" / "game")
    assert invoke("check", "--show-files", ".").stdout.split() == ["bad.ava", "other.ava"]


def test_show_settings_names_the_file_an_inherited_key_comes_from(project, invoke, monkeypatch):
    _extended_project(project)
    monkeypatch.chdir(project / "cfg")
    document = rows(invoke("check", "--show-settings", "--output-format", "json", "game/other.ava"))
    assert document["select"]["source"] == "pyproject.toml (extended)"
    assert document["extend"]["source"] == "game/avalint.toml"
    read = document["configuration-files"]["value"]
    assert read == [str((project / "cfg/game/avalint.toml").resolve()), str((project / "cfg/pyproject.toml").resolve())]


def test_show_settings_names_a_file_extended_from_outside_the_project(project, invoke, tmp_path_factory):
    outside = tmp_path_factory.mktemp("elsewhere") / "shared.toml"
    write(outside, b'select = ["AVA1"]\n')
    write(project / "avalint.toml", f'extend = "{outside}"\n'.encode())
    write(project / "x.ava", CUBE)
    document = rows(invoke("check", "--show-settings", "--output-format", "json", "x.ava"))
    assert str(outside.resolve()) in document["configuration-files"]["value"]
    assert document["select"]["source"] == f"{outside.resolve().as_posix()} (extended)"


def test_rebasing_a_glob_down_into_a_subdirectory():
    from pathlib import Path

    rebase = config_module._rebase
    top, game = Path("/p/cfg"), Path("/p/cfg/game")
    assert rebase("game/skeleton.ava", top, game) == ("./skeleton.ava",)
    assert rebase("other/x.ava", top, game) == ()
    assert rebase("*.ava", top, game) == ("*.ava",)
    assert rebase("game", top, game) == ("game",)  # a name matches anywhere
    assert rebase("game/", top, game) == ("game/",)
    assert rebase("**/x.ava", top, game) == ("./**/x.ava",)
    assert rebase("g*/sub/", top, game) == ("./sub",)
    assert rebase("x/y.ava", game, top) == ("./game/x/y.ava",)
    assert rebase("x/y.ava", Path("/p/a"), Path("/p/b")) == ()


# -- --show-settings ----------------------------------------------------------------------


def test_show_settings_without_a_configuration_says_none_was_found(project, invoke):
    result = invoke("check", "--show-settings")
    lines = {line.split()[0]: line for line in result.stdout.splitlines()}
    assert "(found)" not in lines["configuration"] and "none found" in lines["configuration"]


def test_show_settings_lists_the_cache_directory_once(project, invoke):
    document = rows(invoke("check", "--show-settings", "--output-format", "json"))
    assert sum(".avalint_cache" in pattern for pattern in document["exclude"]["value"]) == 1


def test_show_settings_shows_fixable_timeout_and_html_thumbnails_from_the_file(project, invoke):
    write(project / "avalint.toml", b'fixable = ["AVA1"]\ntimeout = 9\nhtml-thumbnails = 3\n')
    document = rows(invoke("check", "--show-settings", "--output-format", "json"))
    assert document["fixable"] == {"value": ["AVA1"], "source": "avalint.toml"}
    assert document["timeout"] == {"value": 9.0, "source": "avalint.toml"}
    assert document["html-thumbnails"] == {"value": 3, "source": "avalint.toml"}


# -- the new flags ---------------------------------------------------------------------------


def test_fixable_flags_on_the_command_line(project, invoke):
    write(project / "bad.ava", end_id_bytes())

    def fixed(*flags: str) -> int:
        result = invoke("fix", "--isolated", "--check", "--output-format", "json", *flags, "bad.ava")
        return json.loads(result.stdout)["fixed"]

    assert fixed() == 1
    assert fixed("--unfixable", "AVA105") == 0
    assert fixed("--fixable", "AVA2") == 0
    assert fixed("--fixable", "AVA2", "--extend-fixable", "AVA105") == 1
    document = rows(invoke("check", "--isolated", "--show-settings", "--output-format", "json", "--unfixable",
                           "AVA105", "bad.ava"))
    assert document["unfixable"] == {"value": ["AVA105"], "source": "command line"}
    assert invoke("check", "--isolated", "--fixable", "AVA999", "bad.ava").exit_code == 2


def test_max_findings_is_a_run_wide_setting(project, invoke):
    from avalint.cli.common import CommonOptions, resolve

    write(project / "avalint.toml", b"max-findings = 5\n")
    assert resolve(CommonOptions()).max_findings == 5
    assert resolve(CommonOptions(max_findings=2)).max_findings == 2
    assert resolve(CommonOptions(isolated=True)).max_findings is None
    document = rows(invoke("check", "--show-settings", "--output-format", "json", "--max-findings", "7"))
    assert document["max-findings"] == {"value": 7, "source": "command line"}
    assert invoke("check", "--max-findings", "-1").exit_code == 2
    write(project / "avalint.toml", b"max-findings = -1\n")
    result = invoke("check", "--show-settings")
    assert result.exit_code == 2 and "max-findings: must be a whole number" in result.stderr


def test_config_key_value_overrides_the_file(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA1"]\nmax-vertices = 100\n')
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", "--output-format", "json", "--config", "select = ['AVA6']", "--config",
                    "max-vertices = 4", "bad.ava")
    assert [d["code"] for d in json.loads(result.stdout)] == ["AVA601"]
    assert "set in command line" in json.loads(result.stdout)[0]["message"]
    document = rows(invoke("check", "--show-settings", "--output-format", "json", "--config", "max-vertices = 4"))
    assert document["max-vertices"] == {"value": "4", "source": "command line"}
    assert document["configuration"]["value"] == str((project / "avalint.toml").resolve())


def test_config_overrides_with_a_named_file_and_with_isolated(project, invoke):
    write(project / "mine.toml", b'select = ["AVA1"]\n')
    write(project / "bad.ava", end_id_bytes())
    named = invoke("check", "--output-format", "json", "--config", "mine.toml", "--config", "ignore = ['AVA105']",
                   "bad.ava")
    assert named.exit_code == 0 and json.loads(named.stdout) == []
    isolated = invoke("check", "--isolated", "--output-format", "json", "--config", "fail-on = 'info'", "bad.ava")
    assert isolated.exit_code == 1


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("nonsense-key = 1", "--config 'nonsense-key = 1': nonsense-key: unknown key"),
        ("fail-on = 'loud'", "fail-on: must be one of info, warning, error"),
        ("fail-on = ", "not valid TOML"),
        ("extend = 'x.toml'", "extend: cannot be given on the command line"),
    ],
)
def test_a_bad_override_is_exit_2_naming_it(project, invoke, override, message):
    result = invoke("check", "--config", override)
    assert result.exit_code == 2 and message in result.stderr, result.stderr


def test_two_configuration_files_are_a_usage_error(project, invoke):
    write(project / "a.toml", b"")
    write(project / "b.toml", b"")
    assert invoke("check", "--config", "a.toml", "--config", "b.toml").exit_code == 2


# -- bounded configuration files and capped messages ----------------------------------------------


def test_a_deep_dotted_key_is_refused_before_parsing_in_little_memory(project):
    """Issue: 20 000 dotted parts took 1.6 GB in the TOML parser; refused first, in a generous 300 MB."""
    write(project / "avalint.toml", ("severity." + ".".join(["a"] * 20_000) + ' = "error"\n').encode())
    write(project / "x.ava", CUBE)
    probe = (
        "import resource, subprocess, sys\n"
        "r = subprocess.run([sys.executable, '-m', 'avalint', 'check', '.'], capture_output=True)\n"
        "print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
        "sys.stderr.write(r.stderr.decode())\n"
    )
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", probe], cwd=project, capture_output=True, text=True, timeout=300)
    status, peak_kb = map(int, done.stdout.split())
    assert status == 2
    assert "avalint.toml: not read: a dotted key has more than 32 parts" in done.stderr
    assert peak_kb < 300 * 1024


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        (b"x = " + b"[" * 5000 + b"]" * 5000 + b"\n", "nested more than"),
        (b"# " + b"x" * (1024 * 1024) + b"\n", "at most 1048576 bytes"),
    ],
)
def test_other_hostile_configurations_are_refused_naming_the_file(project, invoke, text, reason):
    write(project / "avalint.toml", text)
    result = invoke("check", "--show-settings")
    assert result.exit_code == 2 and "avalint.toml: not read: " in result.stderr and reason in result.stderr


def test_ordinary_dotted_keys_and_dots_in_strings_are_read(project, invoke):
    write(project / "avalint.toml", b'severity.AVA105 = "info"\nper-file-ignores."a.b.c.d.e.f.g" = []\n')
    assert invoke("check", "--show-settings").exit_code == 0


def test_configuration_values_in_messages_are_capped_and_escaped(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA' + b"9" * 5000 + b'\\u001b[31m"]\n')
    result = invoke("check", "--show-settings")
    assert result.exit_code == 2
    assert "\x1b" not in result.stderr and len(result.stderr) < 400, result.stderr
    write(project / "avalint.toml", b'output-format = "' + b"x" * 5000 + b'"\n')
    result = invoke("check", "--show-settings")
    assert result.exit_code == 2 and len(result.stderr) < 500, result.stderr
    write(project / "avalint.toml", b'"' + b"k" * 5000 + b'\\u0007" = 1\n')
    result = invoke("check", "--show-settings")
    assert result.exit_code == 2 and "\x07" not in result.stderr and len(result.stderr) < 2000, result.stderr


def test_a_real_process_reads_a_key_value_override(project):
    write(project / "bad.ava", end_id_bytes())
    result = avalint("check", "--isolated", "--config", "ignore = ['AVA105']", "bad.ava", cwd=project)
    assert result.returncode == 0, result.stderr


def test_the_api_fix_honours_the_configurations_unfixable_as_the_command_line_does(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", b'unfixable = ["AVA105"]\n')
    assert not api.fix("bad.ava", config=True).applied
    assert [fix.code for fix in api.fix("bad.ava").applied] == ["AVA105"]
    result = invoke("fix", "--check", "--output-format", "json", "bad.ava")
    assert json.loads(result.stdout)["fixed"] == 0


def test_config_overrides_reach_the_configuration_closest_to_each_file(project, invoke):
    write(project / "avalint.toml", b'select = ["AVA1"]\n')
    write(project / "sub" / "avalint.toml", b'select = ["AVA105"]\n')
    write(project / "sub" / "bad.ava", end_id_bytes())
    assert json.loads(invoke("check", "--output-format", "json", ".").stdout)[0]["code"] == "AVA105"
    result = invoke("check", "--output-format", "json", "--config", "ignore = ['AVA105']", ".")
    assert result.exit_code == 0 and json.loads(result.stdout) == []
    document = rows(invoke("check", "--show-settings", "--output-format", "json", "--config", "ignore = ['AVA105']",
                           "sub/bad.ava"))
    assert document["ignore"] == {"value": ["AVA105"], "source": "command line"}
    assert document["configuration"]["value"] == str((project / "sub" / "avalint.toml").resolve())


def test_show_settings_names_the_commands_own_flags_as_the_command_line(project, invoke):
    write(project / "avalint.toml", b"timeout = 9\n")
    document = rows(invoke("check", "--show-settings", "--output-format", "json", "--timeout", "5",
                           "--html-thumbnails", "4", "--baseline", "accepted.json"))
    assert document["timeout"] == {"value": 5.0, "source": "command line"}
    assert document["html-thumbnails"] == {"value": 4, "source": "command line"}
    assert document["baseline"] == {"value": str(project / "accepted.json"), "source": "command line"}
    assert rows(invoke("check", "--show-settings", "--output-format", "json"))["timeout"]["source"] == "avalint.toml"


def test_verbose_names_the_files_a_configuration_extends(project, invoke, tmp_path_factory):
    outside = tmp_path_factory.mktemp("shared") / "base.toml"
    write(outside, b'select = ["AVA1"]\n')
    write(project / "avalint.toml", f'extend = "{outside}"\n'.encode())
    write(project / "x.ava", CUBE)
    result = invoke("check", "-v", "x.ava")
    assert f"(extends {outside.resolve()})" in result.stderr

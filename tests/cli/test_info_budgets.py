"""`avalint info` shows the budgets (SPEC §2 group 6): limit, value, pass / fail / not set / unknown."""

from __future__ import annotations

import json

from avalint import dumps
from avalint.analysis.options import OPTIONS
from avalint.format import samples
from tests.cli.cli_helpers import write

CUBE = dumps(samples.cube())  # 8 vertices, 6 patches, 1513 bytes
BUDGETS = [key for key, option in OPTIONS.items() if option.default is None]


def rows(result) -> dict[str, dict]:
    assert result.exit_code == 0, result.stderr
    return {row["option"]: row for row in json.loads(result.stdout)["budgets"]}


def test_without_budgets_the_json_says_not_set_and_the_text_shows_no_table(project, invoke):
    write(project / "cube.ava", CUBE)
    budgets = rows(invoke("info", "--json", "cube.ava"))
    assert list(budgets) == BUDGETS
    assert {row["result"] for row in budgets.values()} == {"not set"}
    assert "budgets:" not in invoke("info", "cube.ava").stdout


def test_set_budgets_pass_or_fail_and_name_where_they_were_set(project, invoke):
    write(project / "avalint.toml", b"max-vertices = 4\nmax-file-size = 100000\n")
    write(project / "cube.ava", CUBE)
    budgets = rows(invoke("info", "--json", "cube.ava"))
    assert budgets["max-vertices"] == {
        "option": "max-vertices", "limit": 4, "value": 8, "at_least": False, "result": "fail",
        "set_in": "avalint.toml",
    }
    assert budgets["max-file-size"]["result"] == "pass" and budgets["max-file-size"]["value"] == len(CUBE)
    assert budgets["max-bones"]["result"] == "not set" and budgets["max-bones"]["value"] == 0
    text = invoke("info", "cube.ava").stdout
    lines = text[text.index("budgets:"):].splitlines()[1:9]
    assert [line.split() for line in lines] == [
        ["option", "limit", "value", "result"],
        ["max-vertices", "4", "8", "fail", "(avalint.toml)"],
        ["max-patches", "not", "set"],
        ["max-texture-side", "not", "set"],
        ["max-total-texture-pixels", "not", "set"],
        ["max-bones", "not", "set"],
        ["max-bone-depth", "not", "set"],
        ["max-file-size", "100000", str(len(CUBE)), "pass", "(avalint.toml)"],
    ]


def test_profile_and_per_file_profiles_reach_info(project, invoke):
    config = b'[per-file-profiles]\n"mobile/**" = "mobile"\n[profiles.mobile]\nmax-patches = 2\n'
    write(project / "avalint.toml", config)
    write(project / "mobile" / "cube.ava", CUBE)
    write(project / "cube.ava", CUBE)
    assert rows(invoke("info", "--json", "mobile/cube.ava"))["max-patches"]["result"] == "fail"
    assert rows(invoke("info", "--json", "cube.ava"))["max-patches"]["result"] == "not set"
    picked = rows(invoke("info", "--json", "--profile", "mobile", "cube.ava"))["max-patches"]
    assert picked["set_in"] == "avalint.toml, profile mobile"
    assert rows(invoke("info", "--json", "--isolated", "mobile/cube.ava"))["max-patches"]["result"] == "not set"
    result = invoke("info", "--profile", "tablet", "cube.ava")
    assert result.exit_code == 2 and "mobile, strict (built in)" in result.stderr


def test_a_value_the_decoding_does_not_tell_is_unknown(project, invoke):
    write(project / "avalint.toml", b"max-vertices = 100\nmax-bones = 1\n")
    write(project / "cut.ava", CUBE[:20])  # cut inside the vertex list: the count is rejected (AVA104)
    budgets = rows(invoke("info", "--json", "cut.ava"))
    assert budgets["max-vertices"]["value"] is None and budgets["max-vertices"]["result"] == "unknown"
    # 0 bones read so far is a lower bound within the limit: it says nothing.
    assert budgets["max-bones"]["at_least"] and budgets["max-bones"]["result"] == "unknown"

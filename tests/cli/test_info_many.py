"""`avalint info` over several files and directories (found as `check` finds them), JSON Lines with
--json, and the configuration options `check` takes."""

from __future__ import annotations

import json

from avalint import dumps
from avalint.format import samples
from tests.cli.cli_helpers import avalint, clean_bytes, write

CUBE = dumps(samples.cube())  # 8 vertices


def lines(result) -> list[dict]:
    return [json.loads(line) for line in result.stdout.splitlines()]


def test_several_files_and_directories_one_json_object_a_line(project, invoke):
    write(project / "models" / "a.ava", CUBE)
    write(project / "models" / "deep" / "b.AVA", clean_bytes())
    write(project / "models" / "build" / "skipped.ava", CUBE)  # a default exclude, as check skips it
    write(project / "models" / "notes.txt", b"not a model")
    write(project / "c.ava", clean_bytes(3, 3))
    result = invoke("info", "--json", "c.ava", "models")
    assert result.exit_code == 0, result.stderr
    summaries = lines(result)
    assert [s["file"] for s in summaries] == ["c.ava", "models/a.ava", "models/deep/b.AVA"]
    assert [s["counts"]["vertices"] for s in summaries] == [16, 8, 9]
    text = invoke("info", "c.ava", "models").stdout
    assert text.count("AVA version 1") == 3 and "\n\nmodels/a.ava: " in text


def test_one_file_is_one_line_of_json_as_before_it_parsed_as_one_object(project, invoke):
    write(project / "cube.ava", CUBE)
    result = invoke("info", "--json", "cube.ava")
    assert result.stdout.count("\n") == 1 and json.loads(result.stdout)["counts"]["patches"] == 6


def test_an_unreadable_file_is_reported_the_others_summarized_exit_2(project):
    write(project / "cube.ava", CUBE)
    result = avalint("info", "--json", "gone.ava", "cube.ava", cwd=project)
    assert result.returncode == 2
    assert [json.loads(line)["file"] for line in result.stdout.decode().splitlines()] == ["cube.ava"]
    assert b"avalint: error: cannot read gone.ava: No such file or directory" in result.stderr


def test_each_file_gets_the_budgets_of_its_own_configuration(project, invoke):
    write(project / "avalint.toml", b"max-vertices = 100\n")
    write(project / "mobile" / "avalint.toml", b"max-vertices = 4\n")
    write(project / "cube.ava", CUBE)
    write(project / "mobile" / "cube.ava", CUBE)
    budgets = {s["file"]: next(b for b in s["budgets"] if b["option"] == "max-vertices")
               for s in lines(invoke("info", "--json", ".", "mobile"))}
    assert budgets["cube.ava"]["result"] == "pass" and budgets["cube.ava"]["set_in"] == "avalint.toml"
    assert budgets["mobile/cube.ava"]["result"] == "fail"
    assert budgets["mobile/cube.ava"]["set_in"] == "mobile/avalint.toml"
    isolated = lines(invoke("info", "--json", "--isolated", "mobile"))[0]["budgets"]
    assert {b["result"] for b in isolated} == {"not set"}
    configured = lines(invoke("info", "--json", "--config", "mobile/avalint.toml", "cube.ava"))[0]["budgets"]
    assert next(b for b in configured if b["option"] == "max-vertices")["result"] == "fail"

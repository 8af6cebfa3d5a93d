"""The baseline through the command line (SPEC §8): adopt, accept, match, rewrite, refuse."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.baseline.baseline_helpers import (
    avalint,
    clean,
    end_id,
    entries,
    negative,
    open_patch,
    unused,
    weldable,
    write,
)

BASELINE = "avalint-baseline.json"


def concise(result) -> list[str]:
    """The finding lines of a concise report (its summary line left out)."""
    return [line for line in result.output.splitlines() if ": AVA" in line]


@pytest.mark.slow
def test_a_repository_of_50_files_adopts_avalint_and_then_fails_only_on_new_findings(project):
    for k in range(50):
        data = unused(5.0 + k) if k % 5 < 3 else end_id() if k % 5 == 3 else clean()
        write(project / "models" / f"part{k % 5}" / f"m{k:02}.ava", data)
    assert avalint("check", cwd=project).returncode == 1

    written = avalint("check", "--write-baseline", cwd=project)
    assert written.returncode == 0, written.stderr
    recorded = entries(project / BASELINE)
    assert len(recorded) == 40
    assert {entry["code"] for entry in recorded} == {"AVA205", "AVA105"}

    accepted = avalint("check", cwd=project)
    assert accepted.returncode == 0, accepted.stdout
    assert b"40 findings accepted by avalint-baseline.json" in accepted.stdout

    write(project / "models" / "part4" / "m04.ava", end_id())  # one new defect in a clean file
    after = avalint("check", "--output-format", "json", cwd=project)
    assert after.returncode == 1
    found = json.loads(after.stdout)
    assert [(d["file"], d["code"]) for d in found] == [(str(Path("models/part4/m04.ava")), "AVA105")]
    assert b"40 findings accepted" in after.stderr
    assert avalint("check", "--no-baseline", cwd=project).returncode == 1


def test_welding_vertices_keeps_the_files_other_findings_accepted(project, invoke):
    write(project / "rig.ava", weldable())
    before = concise(invoke("check", "--output-format", "concise", "--no-baseline"))
    assert invoke("check", "--write-baseline").exit_code == 0

    fixed = invoke("fix", "--unsafe-fixes", "rig.ava")
    assert fixed.exit_code == 0, fixed.output
    assert "0 remaining (4 more accepted by the baseline)" in fixed.stderr

    after = concise(invoke("check", "--output-format", "concise", "--no-baseline"))
    assert len(after) == 4 and all(" AVA505 " in line for line in after)
    assert set(after) - set(before), "the weld renumbers the vertices the findings name"
    result = invoke("check")
    assert result.exit_code == 0, result.output
    assert "4 findings accepted" in result.output
    assert "1 baseline entry is stale" in result.output  # the weld fixed AVA206


def test_a_finding_that_replaces_a_fixed_one_of_its_code_is_new(project, invoke):
    write(project / "mat.ava", negative((0, "roughness"), (1, "ambiance")))
    invoke("check", "--write-baseline")
    write(project / "mat.ava", negative((0, "roughness"), (1, "reflectivity")))
    result = invoke("check", "--output-format", "concise")
    assert result.exit_code == 1
    assert [line.split()[1] for line in concise(result)] == ["AVA403"]
    assert "reflectivity" in concise(result)[0]
    assert "1 baseline entry is stale" in result.output


def test_a_file_gains_a_finding_beyond_its_entries(project, invoke):
    write(project / "mat.ava", negative((0, "roughness"), (1, "ambiance")))
    invoke("check", "--write-baseline")
    write(project / "mat.ava", negative((0, "roughness"), (1, "reflectivity"), (1, "ambiance")))
    result = invoke("check", "--output-format", "json")
    assert result.exit_code == 1
    assert [d["pointer"] for d in json.loads(result.stdout)] == ["/patches/1/attributes/reflectivity"]


def test_the_count_is_per_code_a_fixed_finding_accepts_no_other_code(project, invoke):
    write(project / "mat.ava", negative((0, "roughness")))
    invoke("check", "--write-baseline")
    write(project / "mat.ava", end_id())
    result = invoke("check", "--output-format", "concise")
    assert result.exit_code == 1
    assert [line.split()[1] for line in concise(result)] == ["AVA105"]
    assert "1 baseline entry is stale" in result.output


def test_more_findings_than_entries_reports_the_extra_ones(project, invoke):
    write(project / "a.ava", unused(5.0))
    invoke("check", "--write-baseline")
    write(project / "a.ava", unused(5.0, 6.0, 7.0))
    result = invoke("check", "--output-format", "json")
    assert result.exit_code == 1
    assert [d["pointer"] for d in json.loads(result.stdout)] == ["/vertices/5", "/vertices/6"]
    assert "1 finding accepted" in result.stderr


def test_the_four_open_sides_of_one_patch_are_four_entries(project, invoke):
    write(project / "sheet.ava", open_patch())
    assert invoke("check", "--select", "AVA214", "--write-baseline").exit_code == 0
    recorded = entries(project / BASELINE)
    assert len(recorded) == 4 and len({entry["fingerprint"] for entry in recorded}) == 4
    result = invoke("check", "--select", "AVA214", "--fail-on", "info")
    assert result.exit_code == 0 and "4 findings accepted" in result.output
    # one side's entry gone: exactly one side is new again
    document = json.loads((project / BASELINE).read_text())
    del document["entries"][2]
    (project / BASELINE).write_text(json.dumps(document))
    again = invoke("check", "--select", "AVA214", "--fail-on", "info", "--output-format", "json")
    assert again.exit_code == 1 and len(json.loads(again.stdout)) == 1


def test_a_partial_write_leaves_the_other_entries(project, invoke):
    write(project / "a" / "one.ava", unused(5.0))
    write(project / "b" / "two.ava", unused(5.0))
    invoke("check", "--write-baseline")
    first = (project / BASELINE).read_text()
    write(project / "a" / "one.ava", end_id())
    write(project / "b" / "two.ava", end_id())

    assert invoke("check", "--write-baseline", "a").exit_code == 0
    by_file = {(e["file"], e["code"]) for e in entries(project / BASELINE)}
    assert by_file == {("a/one.ava", "AVA105"), ("b/two.ava", "AVA205")}

    # one --select: only AVA105's entries are rewritten; b's AVA205 entry is not stale to it
    result = invoke("check", "--select", "AVA105", "--write-baseline")
    assert result.exit_code == 0
    by_file = {(e["file"], e["code"]) for e in entries(project / BASELINE)}
    assert by_file == {("a/one.ava", "AVA105"), ("b/two.ava", "AVA105"), ("b/two.ava", "AVA205")}
    assert first != (project / BASELINE).read_text()


def test_a_run_over_some_files_reports_no_other_entry_stale(project, invoke):
    write(project / "a" / "one.ava", unused(5.0))
    write(project / "b" / "two.ava", unused(5.0))
    invoke("check", "--write-baseline")
    write(project / "b" / "two.ava", clean())
    assert "stale" not in invoke("check", "a").output
    assert "1 baseline entry is stale" in invoke("check").output
    (project / "b" / "two.ava").unlink()
    assert "stale" not in invoke("check", "a").output
    assert "1 baseline entry is stale" in invoke("check", "b").output  # a file that no longer exists


def test_reason_survives_a_rewrite_and_a_prune(project, invoke):
    write(project / "a.ava", unused(5.0, 6.0))
    write(project / "b.ava", end_id())
    invoke("check", "--write-baseline")
    document = json.loads((project / BASELINE).read_text())
    for entry in document["entries"]:
        if entry["code"] == "AVA205":
            entry["reason"] = "legacy rig, ticket 12 ✓"
    (project / BASELINE).write_text(json.dumps(document))

    write(project / "b.ava", clean())
    assert invoke("check", "--write-baseline").exit_code == 0
    rewritten = entries(project / BASELINE)
    assert [e.get("reason") for e in rewritten] == ["legacy rig, ticket 12 ✓"] * 2

    write(project / "a.ava", unused(5.0))
    pruned = invoke("check", "--prune-baseline")
    assert pruned.exit_code == 0
    assert [e.get("reason") for e in entries(project / BASELINE)] == ["legacy rig, ticket 12 ✓"]
    assert "stale" not in pruned.stdout


def test_prune_adds_nothing(project, invoke):
    write(project / "a.ava", unused(5.0))
    invoke("check", "--write-baseline")
    write(project / "b.ava", end_id())
    result = invoke("check", "--prune-baseline")
    assert result.exit_code == 1  # the new finding is still new
    assert [e["file"] for e in entries(project / BASELINE)] == ["a.ava"]


def test_the_baseline_is_byte_identical_when_written_twice_sorted_one_entry_a_line(project, invoke):
    for name in ("z.ava", "a.ava", "m/q.ava"):
        write(project / name, unused(5.0, 6.0, 7.0))
    write(project / "e.ava", end_id())
    invoke("check", "--write-baseline")
    first = (project / BASELINE).read_bytes()
    invoke("check", "--write-baseline")
    assert (project / BASELINE).read_bytes() == first
    lines = first.decode().splitlines()
    body = lines[3:-2]
    assert lines[:3] == ["{", '  "avalint-baseline": 1,', '  "entries": [']
    assert len(body) == 10 and all(line.startswith('    {"file": ') for line in body)
    keys = [(e["file"], e["code"], e["fingerprint"]) for e in entries(project / BASELINE)]
    assert keys == sorted(keys)


def test_a_corrupt_baseline_is_exit_2_naming_the_file_and_the_entry(project, invoke):
    write(project / "a.ava", unused(5.0))
    invoke("check", "--write-baseline")
    document = json.loads((project / BASELINE).read_text())
    document["entries"].append({"file": "a.ava", "code": "AVA205"})
    (project / BASELINE).write_text(json.dumps(document))
    result = invoke("check")
    assert result.exit_code == 2
    assert BASELINE in result.stderr and "entry 2" in result.stderr and "fingerprint" in result.stderr
    (project / BASELINE).write_text("{not json")
    result = invoke("check")
    assert result.exit_code == 2 and "not valid JSON" in result.stderr


@pytest.mark.parametrize("opening", ["[", '{"a":'])
def test_a_baseline_nested_100000_deep_is_invalid_naming_the_file(project, invoke, opening):
    write(project / "a.ava", unused(5.0))
    (project / BASELINE).write_text(opening * 100_000)
    result = invoke("check")
    assert result.exit_code == 2
    assert f"{BASELINE}: invalid baseline" in result.stderr and "nested too deeply" in result.stderr
    assert "RecursionError" not in result.stderr and "internal error" not in result.stderr


def test_a_named_baseline_must_exist_and_the_config_key_names_one(project, invoke):
    write(project / "a.ava", unused(5.0))
    missing = invoke("check", "--baseline", "nowhere.json")
    assert missing.exit_code == 2 and "nowhere.json" in missing.stderr and "--write-baseline" in missing.stderr

    (project / "avalint.toml").write_text('fail-on = "warning"\nbaseline = "ci/accepted.json"\n')
    (project / "ci").mkdir()
    assert invoke("check").exit_code == 1  # not written yet: no finding is accepted
    assert invoke("check", "--write-baseline").exit_code == 0
    assert [e["file"] for e in entries(project / "ci" / "accepted.json")] == ["a.ava"]  # outside: as shown
    assert invoke("check").exit_code == 0
    assert not (project / BASELINE).exists()


def test_the_baseline_lives_in_the_project_root_whatever_the_working_directory(project, invoke, monkeypatch):
    write(project / "models" / "deep" / "a.ava", unused(5.0))
    invoke("check", "--write-baseline")
    assert [e["file"] for e in entries(project / BASELINE)] == ["models/deep/a.ava"]
    monkeypatch.chdir(project / "models")
    result = invoke("check", "deep")
    assert result.exit_code == 0 and "1 finding accepted" in result.output


def test_fix_repairs_accepted_findings_but_fails_only_on_new_ones(project, invoke):
    write(project / "a.ava", negative((0, "roughness")))
    data = bytearray(negative((0, "roughness")))
    data[-4:] = b"XXXX"  # AVA105 too: safe to fix
    write(project / "a.ava", bytes(data))
    invoke("check", "--write-baseline")

    result = invoke("fix", "a.ava")
    assert result.exit_code == 0, result.output
    assert "1 finding fixed in 1 file; 0 remaining (1 more accepted by the baseline)." in result.stderr
    assert (project / "a.ava").read_bytes()[-4:] != b"XXXX"
    after = invoke("check")
    assert after.exit_code == 0 and "1 baseline entry is stale" in after.output
    assert invoke("fix", "--no-baseline", "a.ava").exit_code == 1  # AVA403 (a warning) is left


def test_show_accepted_marks_them_in_every_format(project, invoke):
    write(project / "a.ava", unused(5.0))
    write(project / "b.ava", end_id())
    invoke("check", "--write-baseline", "a.ava")

    hidden = json.loads(invoke("check", "--output-format", "json").stdout)
    assert [d["code"] for d in hidden] == ["AVA105"] and "accepted" not in hidden[0]
    shown = invoke("check", "--output-format", "json", "--show-accepted")
    assert shown.exit_code == 1
    assert [(d["code"], d["accepted"]) for d in json.loads(shown.stdout)] == [("AVA205", True), ("AVA105", False)]
    listed = invoke("check", "--output-format", "json-lines", "--show-accepted").stdout
    lines = [json.loads(line) for line in listed.splitlines()]
    assert [d["accepted"] for d in lines] == [True, False]
    assert "[accepted]" in invoke("check", "--output-format", "concise", "--show-accepted").output
    text = invoke("check", "--show-accepted").output
    assert "accepted (baseline)" in text and "1 finding accepted by avalint-baseline.json, shown as accepted" in text
    github = invoke("check", "--output-format", "github").output
    assert "AVA205" not in github and "1 finding accepted" in github


def test_write_baseline_refuses_no_baseline(project, invoke):
    result = invoke("check", "--write-baseline", "--no-baseline")
    assert result.exit_code == 2 and "--no-baseline" in result.stderr


def test_standard_input_is_entered_under_the_name_reports_show(project, invoke):
    args = ("check", "-", "--stdin-filename", "piped/model.ava")
    assert invoke(*args, "--write-baseline", input=unused(5.0)).exit_code == 0
    assert [e["file"] for e in entries(project / BASELINE)] == ["piped/model.ava"]
    assert invoke(*args, input=unused(5.0)).exit_code == 0
    assert invoke(*args, input=unused(5.0, 6.0)).exit_code == 1

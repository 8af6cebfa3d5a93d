"""Every output format (SPEC §4): text, concise, json, json-lines, sarif (against the vendored schema), github."""

from __future__ import annotations

import json
import re
from pathlib import Path

import jsonschema
import pytest

from avalint.core.diagnostics import Applicability, Diagnostic, Fix, Severity
from avalint.reporting.reporters import FLOOD_LIMIT, FileReport, Report, excerpts_for, render
from tests.cli.cli_helpers import ONLY, avalint, clean_bytes, end_id_bytes, write

SCHEMA = json.loads((Path(__file__).parent / "data" / "sarif-schema-2.1.0.json").read_text())
FIELDS = {"file", "code", "rule", "severity", "message", "offset", "length", "pointer", "fix"}
ANSI = "\x1b["


def diagnostic(code="AVA211", pointer="/patches/0/controls/p2", offset=16, severity=Severity.WARNING, **more):
    values = dict(file="m.ava", code=code, rule="edge-crack", severity=severity, message="the curves differ",
                  offset=offset, length=12, pointer=pointer, fix=None)
    values.update(more)
    return Diagnostic(**values)


def report_of(*files: FileReport, **options) -> Report:
    from avalint.cli.check import rule_infos

    return Report(files=list(files), rules=rule_infos(), version="0.1.0", **options)


@pytest.fixture
def bad(project):
    data = end_id_bytes()
    write(project / "bad.ava", data)
    return data


# -- text ------------------------------------------------------------------------------


def test_text_shows_code_rule_pointer_hex_offset_dump_and_summary(bad, invoke):
    result = invoke("check", *ONLY, "bad.ava")
    assert result.exit_code == 1
    out = result.stdout
    offset = len(bad) - 4
    assert ANSI not in out
    lines = out.splitlines()
    assert lines[0] == "bad.ava"
    head = next(line for line in lines if "AVA105" in line)
    assert "error" in head and "end-id-mismatch" in head and f"0x{offset:x}" in head and "/end_id" in head
    row_start = offset - offset % 16
    row = next(i for i, line in enumerate(lines) if line.strip().startswith(f"{row_start:08x}"))
    dumped = lines[row].split()[1:]
    assert dumped[: len(bad) - row_start] == [f"{b:02x}" for b in bad[row_start:]]
    carets = lines[row + 1]
    first_hex = lines[row].index(f"{row_start:08x}") + 10  # the offset column, then two spaces
    marked = {(i - first_hex) // 3 for i, ch in enumerate(carets) if ch == "^" and (i - first_hex) % 3 != 2}
    assert marked == set(range(offset - row_start, offset - row_start + 4))
    assert lines[-1].startswith("Found 1 finding (1 error) in 1 of 1 file")


def test_text_flood_control_caps_each_rule_per_file_machine_formats_keep_all():
    many = [diagnostic(pointer=f"/patches/{i}/controls/p2", offset=232 * i + 17) for i in range(FLOOD_LIMIT + 5)]
    other = [
        diagnostic(code="AVA212", rule="non-manifold-edge", pointer=f"/patches/{i}", offset=232 * i + 9)
        for i in range(3)
    ]
    diagnostics = sorted(many + other, key=Diagnostic.sort_key)
    data = bytes(range(256)) * 40
    file = FileReport("m.ava", "m.ava", len(data), diagnostics, excerpts_for(diagnostics, data))
    text = render("text", report_of(file))
    heads = [line.split()[1] for line in text.splitlines() if line.split()[:1] == ["warning"]]
    assert heads.count("AVA211") == FLOOD_LIMIT and heads.count("AVA212") == 3
    assert "… and 5 more AVA211 edge-crack" in text
    assert len(json.loads(render("json", report_of(file)))) == FLOOD_LIMIT + 8
    assert len(render("json-lines", report_of(file)).splitlines()) == FLOOD_LIMIT + 8
    assert len(render("concise", report_of(file, quiet=1)).splitlines()) == FLOOD_LIMIT + 8
    assert len(excerpts_for(diagnostics, data)) == FLOOD_LIMIT + 3  # only the bytes that are shown


def test_text_at_end_of_file_and_without_offset():
    at_end = diagnostic(code="AVA103", offset=40, length=0, pointer="/patches/0")
    nowhere = diagnostic(code="AVA100", offset=None, length=None, pointer="")
    file = FileReport("m.ava", "m.ava", 40, [at_end, nowhere], excerpts_for([at_end, nowhere], bytes(40)))
    text = render("text", report_of(file))
    assert "end of the file" in text
    assert "AVA100" in text


@pytest.mark.parametrize(
    ("env", "flag", "colored"),
    [
        ({}, None, False),  # the runner's stdout is not a terminal
        ({"FORCE_COLOR": "1"}, None, True),
        ({"NO_COLOR": "1"}, None, False),
        ({"NO_COLOR": "1", "FORCE_COLOR": "1"}, None, False),
        ({"FORCE_COLOR": "0"}, None, False),
        ({"NO_COLOR": "1"}, "always", True),
        ({"FORCE_COLOR": "1"}, "never", False),
        ({}, "always", True),
    ],
)
def test_color_honors_no_color_and_force_color(bad, invoke, env, flag, colored):
    args = ["check", *ONLY, "bad.ava"] + (["--color", flag] if flag else [])
    for output_format in ("text", "concise"):
        result = invoke(*args, "--output-format", output_format, env=env)
        assert (ANSI in result.stdout) is colored, (output_format, env, flag)


def test_machine_formats_are_never_colored(bad, invoke):
    for output_format in ("json", "json-lines", "sarif", "github"):
        result = invoke("check", *ONLY, "--color", "always", "--output-format", output_format, "bad.ava")
        assert ANSI not in result.stdout


def test_force_color_through_a_real_process(bad, project):
    colored = avalint("check", *ONLY, "bad.ava", cwd=project, env={"FORCE_COLOR": "1"})
    plain = avalint("check", *ONLY, "bad.ava", cwd=project, env={"FORCE_COLOR": "1", "NO_COLOR": "1"})
    assert colored.returncode == plain.returncode == 1
    assert ANSI.encode() in colored.stdout and ANSI.encode() not in plain.stdout


# -- concise, json, json-lines ---------------------------------------------------------------


def test_concise_lines(bad, invoke):
    result = invoke("check", *ONLY, "--output-format", "concise", "bad.ava", "missing.ava")
    lines = result.stdout.splitlines()
    assert re.fullmatch(rf"bad\.ava:0x{len(bad) - 4:x}: AVA105 \[error\] \S.*", lines[0])
    assert re.fullmatch(r"missing\.ava: AVA100 \[error\] \S.*", lines[1])
    assert lines[2].startswith("Found 2 findings")
    quiet = invoke("check", *ONLY, "-q", "--output-format", "concise", "bad.ava")
    assert len(quiet.stdout.splitlines()) == 1


def test_json_has_every_spec_field(bad, invoke):
    result = invoke("check", *ONLY, "--output-format", "json", "bad.ava", "missing.ava")
    items = json.loads(result.stdout)
    assert [set(item) for item in items] == [FIELDS, FIELDS]
    first, second = items
    assert (first["code"], first["pointer"], first["offset"], first["length"]) == ("AVA105", "/end_id", len(bad) - 4, 4)
    assert first["fix"] == {"applicability": "safe", "description": first["fix"]["description"]}
    assert (second["code"], second["offset"], second["fix"]) == ("AVA100", None, None)


def test_json_of_a_clean_run_is_an_empty_array(project, invoke):
    write(project / "good.ava", clean_bytes())
    assert json.loads(invoke("check", *ONLY, "--output-format", "json", "good.ava").stdout) == []
    assert invoke("check", *ONLY, "--output-format", "json-lines", "good.ava").stdout == ""


def test_json_lines_one_object_a_line(bad, invoke):
    result = invoke("check", *ONLY, "--output-format", "json-lines", "bad.ava", "missing.ava")
    items = [json.loads(line) for line in result.stdout.splitlines()]
    assert [(i["code"], i["file"]) for i in items] == [("AVA105", "bad.ava"), ("AVA100", "missing.ava")]
    assert all(set(item) == FIELDS for item in items)


def test_output_format_from_the_environment(bad, invoke):
    result = invoke("check", *ONLY, "bad.ava", env={"AVALINT_OUTPUT_FORMAT": "json"})
    assert [d["code"] for d in json.loads(result.stdout)] == ["AVA105"]


# -- sarif -------------------------------------------------------------------------------------


def sarif_of(result) -> dict:
    document = json.loads(result.stdout)
    jsonschema.Draft4Validator(SCHEMA).validate(document)
    return document


def test_sarif_validates_and_locates_findings(project, invoke):
    small, large = end_id_bytes(1, 1), end_id_bytes(4, 3)
    write(project / "small.ava", small)
    write(project / "sub dir" / "large.ava", large)
    result = invoke("check", *ONLY, "--output-format", "sarif", "small.ava", "sub dir", "missing.ava")
    assert result.exit_code == 1
    document = sarif_of(result)
    assert document["version"] == "2.1.0"
    run = document["runs"][0]
    driver = run["tool"]["driver"]
    assert driver["name"] == "avalint"
    listed = {rule["id"]: rule for rule in driver["rules"]}
    assert listed["AVA105"]["name"] == "end-id-mismatch"
    assert listed["AVA105"]["defaultConfiguration"]["level"] == "error"
    assert listed["AVA105"]["shortDescription"]["text"] and listed["AVA105"]["fullDescription"]["text"]
    results = run["results"]
    assert [r["ruleId"] for r in results] == ["AVA105", "AVA105", "AVA100"]
    for r in results:
        assert driver["rules"][r["ruleIndex"]]["id"] == r["ruleId"]
    locations = [r["locations"][0] for r in results]
    uris = [loc["physicalLocation"]["artifactLocation"]["uri"] for loc in locations]
    assert uris == ["small.ava", "sub%20dir/large.ava", "missing.ava"]
    assert all(loc["physicalLocation"]["artifactLocation"]["uriBaseId"] == "%SRCROOT%" for loc in locations)
    regions = [loc["physicalLocation"]["region"] for loc in locations]
    assert regions[0] == {"startLine": 1, "byteOffset": len(small) - 4, "byteLength": 4}
    assert regions[1] == {"startLine": 1, "byteOffset": len(large) - 4, "byteLength": 4}
    assert regions[2] == {"startLine": 1}
    assert locations[0]["logicalLocations"][0]["fullyQualifiedName"] == "/end_id"
    # fingerprints come from code + pointer: the same finding at different offsets keeps its identity
    prints = [r["partialFingerprints"] for r in results]
    assert prints[0] == prints[1] and prints[0] != prints[2]
    assert run["originalUriBaseIds"]["%SRCROOT%"]["uri"].endswith("/")


def test_sarif_file_outside_the_working_directory_gets_an_absolute_uri(project, invoke, tmp_path_factory):
    outside = tmp_path_factory.mktemp("elsewhere") / "far.ava"
    write(outside, end_id_bytes())
    location = sarif_of(invoke("check", *ONLY, "--output-format", "sarif", str(outside)))["runs"][0]["results"][0]
    artifact = location["locations"][0]["physicalLocation"]["artifactLocation"]
    assert artifact["uri"] == outside.resolve().as_uri()
    assert "uriBaseId" not in artifact


def test_sarif_of_a_clean_run_validates(project, invoke):
    write(project / "good.ava", clean_bytes())
    document = sarif_of(invoke("check", *ONLY, "--output-format", "sarif", "good.ava"))
    assert document["runs"][0]["results"] == []


def test_sarif_through_a_real_process_with_severity_overrides(project):
    write(project / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", b'select = ["AVA105"]\nseverity = { AVA105 = "info" }\n')
    result = avalint("check", "--output-format", "sarif", "--fail-on", "info", "bad.ava", cwd=project)
    assert result.returncode == 1
    document = json.loads(result.stdout)
    jsonschema.Draft4Validator(SCHEMA).validate(document)
    assert document["runs"][0]["results"][0]["level"] == "note"


def test_sarif_names_why_a_file_was_not_read_from_the_rule_that_reports_unreadable_paths():
    """The notification's text is the finding of the rule flagged ``reports_unreadable``, whatever its code."""
    from dataclasses import replace

    from avalint.cli.check import rule_infos

    infos = rule_infos()
    (unreadable,) = [info for info in infos.values() if info.reports_unreadable]
    assert unreadable.name == "unreadable-file"
    renamed = {code: info for code, info in infos.items() if info is not unreadable}
    renamed["AVA190"] = replace(unreadable, code="AVA190", reports_unreadable=True)
    renamed["AVA100"] = replace(unreadable, reports_unreadable=False)  # the old code, no longer that rule
    reasons = [
        diagnostic(code=code, rule="unreadable-file", severity=Severity.ERROR, message=text, offset=None, pointer="")
        for code, text in (("AVA100", "not this one"), ("AVA190", "gone.ava could not be read: it is a FIFO"))
    ]
    report = Report(files=[FileReport("gone.ava", "gone.ava", None, reasons)], rules=renamed, version="0.1.0")
    document = json.loads(render("sarif", report))
    jsonschema.Draft4Validator(SCHEMA).validate(document)
    (note,) = document["runs"][0]["invocations"][0]["toolExecutionNotifications"]
    assert note["message"]["text"] == "gone.ava could not be read: it is a FIFO"


# -- github ----------------------------------------------------------------------------------


def test_github_workflow_commands(bad, invoke):
    result = invoke("check", *ONLY, "--output-format", "github", "bad.ava", "missing.ava")
    lines = result.stdout.splitlines()
    assert lines[0].startswith("::error file=bad.ava,line=1,title=AVA105 end-id-mismatch::")
    assert f"0x{len(bad) - 4:x}" in lines[0] and "/end_id" in lines[0]
    assert lines[1].startswith("::error file=missing.ava,line=1,title=AVA100 unreadable-file::")
    assert len(lines) == 2


def test_github_levels_escaping_and_closing_summary():
    from avalint.reporting.reporters.github import ANNOTATIONS_PER_LEVEL

    tricky = diagnostic(
        file="a:b,c%.ava",
        message="50% done\r\nnext line",
        severity=Severity.INFO,
        fix=Fix(Applicability.SAFE, "re-pack"),
    )
    warn = diagnostic(severity=Severity.WARNING)
    text = render("github", report_of(FileReport("a:b,c%.ava", None, 100, [tricky, warn])))
    lines = text.splitlines()
    assert lines[0] == (
        "::notice file=a%3Ab%2Cc%25.ava,line=1,title=AVA211 edge-crack::"
        "50%25 done%0D%0Anext line (at 0x10, /patches/0/controls/p2)"
    )
    assert lines[1].startswith("::warning file=")
    assert len(lines) == 2  # nothing GitHub leaves out: no closing line

    errors = [diagnostic(severity=Severity.ERROR, pointer=f"/patches/{i}") for i in range(ANNOTATIONS_PER_LEVEL + 3)]
    lines = render("github", report_of(FileReport("m.ava", "m.ava", 100, errors))).splitlines()
    assert len(lines) == ANNOTATIONS_PER_LEVEL + 4
    assert not lines[-1].startswith("::")
    assert "13 findings" in lines[-1] and "3 appear only in this log" in lines[-1]


def test_statistics_in_machine_formats_is_data(bad, invoke):
    result = invoke("check", *ONLY, "--statistics", "--output-format", "json-lines", "bad.ava")
    assert [json.loads(line)["code"] for line in result.stdout.splitlines()] == ["AVA105"]

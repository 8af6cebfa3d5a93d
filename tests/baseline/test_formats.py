"""The junit, gitlab and report formats, SARIF provenance and its cap, github's closing summary."""

from __future__ import annotations

import hashlib
import json
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import jsonschema
import pytest

from avalint.reporting.reporters import sarif as sarif_format
from avalint.reporting.reporters.report import schema
from tests.baseline.baseline_helpers import avalint, clean, end_id, open_patch, unused, write

SARIF_SCHEMA = json.loads((Path(__file__).parents[1] / "cli" / "data" / "sarif-schema-2.1.0.json").read_text())


def two_bad_one_clean(project: Path) -> None:
    write(project / "a.ava", unused(5.0, 6.0))
    write(project / "b.ava", end_id())
    write(project / "sub" / "clean.ava", clean())


# -- junit --------------------------------------------------------------------------------------


def test_junit_has_a_case_per_finding_and_a_passing_case_per_clean_file(project, invoke):
    two_bad_one_clean(project)
    result = invoke("check", "--output-format", "junit")
    assert result.exit_code == 1
    root = ElementTree.fromstring(result.stdout)
    cases = root.findall("./testsuite/testcase")
    assert [(case.get("classname"), case.find("failure") is not None) for case in cases] == [
        ("a.ava", True), ("a.ava", True), ("b.ava", True), ("sub/clean.ava", False),
    ]
    assert cases[2].find("failure").get("type") == "AVA105"
    suite = root.find("testsuite")
    assert (suite.get("tests"), suite.get("failures"), suite.get("skipped")) == ("4", "3", "0")


def test_junit_skips_accepted_findings_and_escapes_what_xml_cannot_carry(project, invoke):
    write(project / "odd\x1bname.ava", end_id())
    write(project / "a.ava", unused(5.0))
    invoke("check", "--write-baseline", "a.ava")
    hidden = ElementTree.fromstring(invoke("check", "--output-format", "junit").stdout)
    assert [case.get("classname") for case in hidden.iter("testcase")] == ["a.ava", "odd\\x1bname.ava"]
    assert hidden.find("./testsuite/testcase").find("failure") is None  # a.ava: clean once accepted
    properties = {p.get("name"): p.get("value") for p in hidden.iter("property")}
    assert properties["accepted"] == "1"
    shown = ElementTree.fromstring(invoke("check", "--output-format", "junit", "--show-accepted").stdout)
    first = shown.find("./testsuite/testcase")
    assert first.find("skipped").get("message") == "accepted by the baseline"


# -- gitlab -------------------------------------------------------------------------------------


def test_gitlab_code_quality_fingerprints_are_unique_and_include_the_path(project, invoke):
    for name in ("a.ava", "b.ava"):
        write(project / name, open_patch())
    result = invoke("check", "--select", "AVA214,AVA205", "--output-format", "gitlab")
    issues = json.loads(result.stdout)
    assert len(issues) == 8
    assert len({issue["fingerprint"] for issue in issues}) == 8  # two files, four sides each
    first = issues[0]
    assert set(first) == {"description", "check_name", "fingerprint", "severity", "location"}
    assert first["location"] == {"path": "a.ava", "lines": {"begin": 1}}
    assert first["severity"] == "info" and first["check_name"] == "AVA214"
    other = [issue for issue in issues if issue["location"]["path"] == "b.ava"][0]
    assert first["fingerprint"] != other["fingerprint"]  # the same finding in another file


def test_gitlab_leaves_accepted_findings_out_and_says_so_on_stderr(project, invoke):
    two_bad_one_clean(project)
    invoke("check", "--write-baseline", "a.ava")
    result = invoke("check", "--output-format", "gitlab")
    assert [issue["check_name"] for issue in json.loads(result.stdout)] == ["AVA105"]
    assert "2 findings accepted" in result.stderr


# -- report -------------------------------------------------------------------------------------


def report_of(*args, cwd) -> dict:
    result = avalint("check", "--output-format", "report", *args, cwd=cwd)
    document = json.loads(result.stdout)
    jsonschema.validate(document, schema())
    return document


def test_report_says_what_was_checked_and_how(project):
    two_bad_one_clean(project)
    write(project / "cut.ava", clean()[:200])
    (project / "avalint.toml").write_text('fail-on = "warning"\nper-file-ignores = { "b.ava" = ["AVA105"] }\n')
    document = report_of("--no-cache", ".", "missing.ava", cwd=project)
    assert document["tool"]["name"] == "avalint" and document["tool"]["version"]
    assert document["invocation"]["command"][1:] == ["check", "--output-format", "report", "--no-cache", ".",
                                                     "missing.ava"]
    configuration = document["configuration"]
    assert configuration["fail_on"] == "warning" and "AVA105" in configuration["selected"]
    assert configuration["options"]["edge-tolerance"] == 1e-6
    files = {file["path"]: file for file in document["files"]}
    a = files["a.ava"]
    assert a["status"] == "checked" and a["size"] == len(unused(5.0, 6.0))
    assert a["sha256"] == hashlib.sha256(unused(5.0, 6.0)).hexdigest()
    assert a["info"] == {"vertices": 6, "patches": 1, "textures": 0, "bones": 0, "complete": True}
    assert a["counts"] == {"error": 0, "warning": 2, "info": 0}
    assert [d["code"] for d in a["diagnostics"]] == ["AVA205", "AVA205"]
    assert {"code": "AVA105", "reason": "per-file-ignores"} in files["b.ava"]["rules"]["skipped"]
    cut = files["cut.ava"]["rules"]
    assert {"code": "AVA205", "reason": "needs_whole_file"} in cut["skipped"] and "AVA205" not in cut["run"]
    missing = files["missing.ava"]
    assert missing["status"] == "unreadable" and missing["sha256"] is None and missing["rules"]["run"] == ["AVA100"]
    assert document["summary"]["files"] == 5 and document["summary"]["unreadable"] == 1


@pytest.mark.slow
def test_a_cached_file_is_checked_and_its_report_is_the_same(project):
    two_bad_one_clean(project)
    first = report_of(cwd=project)
    second = report_of(cwd=project)  # served from the cache
    assert [f["status"] for f in second["files"]] == ["checked"] * 3
    assert [f["sha256"] for f in first["files"]] == [f["sha256"] for f in second["files"]]


def test_report_counts_accepted_findings_and_marks_them_when_shown(project, invoke):
    two_bad_one_clean(project)
    invoke("check", "--write-baseline", "a.ava")
    document = report_of(cwd=project)
    assert document["summary"]["accepted"] == 2 and document["configuration"]["baseline"].endswith(
        "avalint-baseline.json")
    assert {f["path"]: len(f["diagnostics"]) for f in document["files"]}["a.ava"] == 0
    shown = report_of("--show-accepted", cwd=project)
    a = [f for f in shown["files"] if f["path"] == "a.ava"][0]
    assert [d["accepted"] for d in a["diagnostics"]] == [True, True] and a["counts"]["warning"] == 0


# -- sarif provenance and cap -------------------------------------------------------------------


def sarif_run(result) -> dict:
    document = json.loads(result.stdout)
    jsonschema.validate(document, SARIF_SCHEMA)
    return document["runs"][0]


def test_sarif_carries_the_provenance(project):
    two_bad_one_clean(project)
    run = sarif_run(avalint("check", "--output-format", "sarif", ".", "missing.ava", cwd=project))
    assert run["tool"]["driver"]["version"]
    invocation = run["invocations"][0]
    assert invocation["executionSuccessful"] is True
    assert "check --output-format sarif" in invocation["commandLine"]
    assert invocation["startTimeUtc"] <= invocation["endTimeUtc"]
    notes = invocation["toolExecutionNotifications"]
    assert len(notes) == 1 and notes[0]["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == "missing.ava"
    artifacts = {a["location"]["uri"]: a for a in run["artifacts"]}
    assert artifacts["a.ava"]["length"] == len(unused(5.0, 6.0))
    assert artifacts["a.ava"]["hashes"] == {"sha-256": hashlib.sha256(unused(5.0, 6.0)).hexdigest()}
    assert "sub/clean.ava" in artifacts  # every file checked, not only those with findings
    for result in run["results"]:
        location = result["locations"][0]["physicalLocation"]["artifactLocation"]
        assert run["artifacts"][location["index"]]["location"]["uri"] == location["uri"]


def test_sarif_keeps_the_new_and_most_severe_results_under_the_cap(project, invoke, monkeypatch):
    write(project / "a.ava", unused(5.0, 6.0, 7.0))
    write(project / "b.ava", end_id())
    invoke("check", "--write-baseline", "a.ava")
    write(project / "c.ava", unused(5.0))
    monkeypatch.setattr(sarif_format, "MAX_RESULTS", 3)
    run = sarif_run(invoke("check", "--output-format", "sarif", "--show-accepted"))
    kept = [(r["ruleId"], "suppressions" in r) for r in run["results"]]
    assert sorted(kept) == [("AVA105", False), ("AVA205", False), ("AVA205", True)]
    assert run["properties"]["resultsOmitted"] == 2 and run["properties"]["resultsLimit"] == 3


# -- github -------------------------------------------------------------------------------------


def test_github_closing_summary_names_the_format_that_lists_everything(project, invoke):
    write(project / "a.ava", unused(*[float(k) + 5.0 for k in range(13)]))
    lines = invoke("check", "--output-format", "github").stdout.splitlines()
    assert "--output-format concise" in lines[-1]
    listed = invoke("check", "--output-format", "concise").stdout.splitlines()
    assert sum(": AVA205 " in line for line in listed) == 13


@pytest.mark.parametrize("output_format", ["junit", "gitlab", "report"])
def test_an_empty_run_is_still_a_valid_document(project, invoke, output_format):
    result = invoke("check", "--output-format", output_format, ".")
    assert result.exit_code == 0
    if output_format == "junit":
        assert ElementTree.fromstring(result.stdout).get("tests") == "0"
    else:
        json.loads(result.stdout)

"""SARIF and the baseline (SPEC §8): accepted results left out or suppressed, counts in run.properties."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema

from tests.baseline.baseline_helpers import end_id, open_patch, unused, write

SCHEMA = json.loads((Path(__file__).parents[1] / "cli" / "data" / "sarif-schema-2.1.0.json").read_text())


def sarif(invoke, *args) -> dict:
    result = invoke("check", "--output-format", "sarif", *args)
    document = json.loads(result.stdout)
    jsonschema.validate(document, SCHEMA)
    return document


def test_accepted_results_are_left_out_and_counted(project, invoke):
    write(project / "a.ava", unused(5.0, 6.0))
    write(project / "b.ava", end_id())
    invoke("check", "--write-baseline", "a.ava")
    run = sarif(invoke)["runs"][0]
    assert [r["ruleId"] for r in run["results"]] == ["AVA105"]
    assert run["properties"]["accepted"] == 2 and run["properties"]["baseline"] == "avalint-baseline.json"


def test_show_accepted_suppresses_them_externally_with_the_reason(project, invoke):
    write(project / "a.ava", unused(5.0))
    invoke("check", "--write-baseline")
    document = json.loads((project / "avalint-baseline.json").read_text())
    document["entries"][0]["reason"] = "kept for the old exporter"
    (project / "avalint-baseline.json").write_text(json.dumps(document))
    results = sarif(invoke, "--show-accepted")["runs"][0]["results"]
    assert [r["suppressions"] for r in results] == [
        [{"kind": "external", "status": "accepted", "justification": "kept for the old exporter"}]
    ]


def test_the_four_sides_of_one_patch_have_four_fingerprints(project, invoke):
    write(project / "sheet.ava", open_patch())
    results = sarif(invoke, "--select", "AVA214")["runs"][0]["results"]
    prints = {r["partialFingerprints"]["avalint/v2"] for r in results}
    assert len(results) == 4 and len(prints) == 4
    assert {r["locations"][0]["logicalLocations"][0]["fullyQualifiedName"] for r in results} == {"/patches/0"}

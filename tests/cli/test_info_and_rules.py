"""``avalint info`` (counts, bounding box, textures, the bone tree, anomalies) and ``avalint rules`` / ``rule``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from avalint import dumps
from avalint.analysis.registry import rules
from avalint.analysis.rule import DOC_SECTIONS
from avalint.cli.info import MAX_BONE_LINES, MAX_DEPTH, bone_tree_lines
from avalint.format import samples
from tests.cli.cli_helpers import avalint, clean_bytes, cut_bytes, end_id_bytes, write


def textured_boned() -> bytes:
    model = samples.with_textures(samples.grid(3, 2), {0: samples.gradient(8, 4), 4: samples.noise(3, 5)})
    model.bones = samples.bones_covering(len(model.vertices), 4)
    return dumps(model)


def test_info_json_counts_box_textures_bones(project, invoke):
    data = textured_boned()
    write(project / "m.ava", data)
    result = invoke("info", "--json", "m.ava")
    assert result.exit_code == 0
    summary = json.loads(result.stdout)
    assert summary["size"] == len(data) and summary["complete"] is True
    assert summary["counts"]["vertices"] == 12 and summary["counts"]["patches"] == 6
    assert summary["counts"]["textures"] == 2 and summary["counts"]["bones"] == 4
    assert summary["bounding_box"]["min"] == [0.0, 0.0, 0.0] and summary["bounding_box"]["max"] == [3.0, 2.0, 0.0]
    assert [(t["patch"], t["width"], t["height"]) for t in summary["textures"]] == [(0, 8, 4), (4, 3, 5)]
    assert all(t["size"] > 0 and t["decodable"] for t in summary["textures"])
    assert [b["parent"] for b in summary["bones"]] == [None, 0, 0, 0]
    assert summary["anomalies"] == []


def test_info_text_draws_the_tree(project, invoke):
    write(project / "m.ava", textured_boned())
    out = invoke("info", "m.ava").stdout
    assert "8 x 4" in out and "3 x 5" in out
    tree = [line for line in out.splitlines() if "bone_" in line]
    assert tree[0].lstrip().startswith("└── bone_0")
    assert [line.lstrip().split()[0] for line in tree[1:]] == ["├──", "├──", "└──"]


def test_info_lists_decoder_anomalies(project, invoke):
    write(project / "cut.ava", cut_bytes())
    write(project / "end.ava", end_id_bytes())
    cut = json.loads(invoke("info", "--json", "cut.ava").stdout)
    assert cut["complete"] is False
    assert {a["code"] for a in cut["anomalies"]} & {"AVA103", "AVA104"}
    end = json.loads(invoke("info", "--json", "end.ava").stdout)
    assert [(a["code"], a["pointer"]) for a in end["anomalies"]] == [("AVA105", "/end_id")]
    assert "AVA105" in invoke("info", "end.ava").stdout


@pytest.mark.slow
def test_info_of_a_100000_bone_chain_does_not_recurse_and_is_capped(project):
    model = samples.grid(1, 1)
    model.bones = samples.bones_covering(4, 100_000, chain=True)
    write(project / "deep.ava", dumps(model))
    result = avalint("info", "deep.ava", cwd=project)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.decode().splitlines()
    assert len(lines) < MAX_DEPTH + 20
    assert any(f"{100_000 - MAX_DEPTH} deeper bones" in line for line in lines)
    summary = json.loads(avalint("info", "--json", "deep.ava", cwd=project).stdout)
    assert summary["counts"]["bones"] == 100_000 and summary["bones"][-1]["parent"] == 99_998


def test_bone_tree_lines_cap_the_line_count():
    bones = [{"index": i, "name": f"b{i}", "parent": None if i == 0 else 0, "vertices": 0} for i in range(1000)]
    lines = bone_tree_lines(bones)
    assert len(lines) == MAX_BONE_LINES + 1
    assert "more bones not drawn" in lines[-1]


def test_info_of_stdin_and_of_an_unreadable_path(project, invoke):
    result = invoke("info", "--json", "-", input=clean_bytes())
    assert json.loads(result.stdout)["counts"]["patches"] == 4
    missing = invoke("info", "missing.ava")
    assert missing.exit_code == 2 and "missing.ava" in missing.stderr


def test_info_of_non_finite_vertices_leaves_them_out_of_the_box(project, invoke):
    model = samples.grid(1, 1)
    model.vertices = np.array(model.vertices)
    model.vertices[0] = np.nan
    write(project / "nan.ava", dumps(model))
    box = json.loads(invoke("info", "--json", "nan.ava").stdout)["bounding_box"]
    assert box["non_finite_vertices"] == 1 and box["min"] == [0.0, 0.0, 0.0]


def test_rules_json_lists_the_registry(invoke):
    result = invoke("rules", "--json")
    rows = json.loads(result.stdout)
    catalog = rules()
    assert [row["code"] for row in rows] == list(catalog)
    for row in rows:
        rule = catalog[row["code"]].rule
        assert (row["name"], row["severity"], row["default_enabled"]) == (
            rule.name,
            rule.severity.value,
            rule.default_enabled,
        )
        assert row["fix"] == (None if rule.fix_applicability is None else rule.fix_applicability.value)


def test_rules_table_has_a_line_per_rule(invoke):
    lines = invoke("rules").stdout.splitlines()
    assert [line.split()[0] for line in lines[1:]] == list(rules())


def test_rule_prints_the_documentation_by_code_or_name(invoke):
    by_code = invoke("rule", "AVA105")
    assert by_code.exit_code == 0
    assert by_code.stdout.startswith("AVA105 end-id-mismatch\n")
    positions = [by_code.stdout.index(f"\n{section}\n") for section in DOC_SECTIONS]
    assert positions == sorted(positions)
    assert invoke("rule", "end-id-mismatch").stdout == by_code.stdout
    assert invoke("rule", "ava105").stdout == by_code.stdout


def test_unknown_rule_exits_2(invoke):
    result = invoke("rule", "AVA999")
    assert result.exit_code == 2 and "AVA999" in result.stderr


def test_rule_all_documents_every_rule(invoke):
    lines = invoke("rule", "--all").stdout.splitlines()
    headers = [lines[i - 1].split()[0] for i in range(1, len(lines)) if lines[i].startswith("===")]
    assert headers == list(rules())


def test_rule_json_is_the_rules_row_and_its_documentation(invoke):
    document = json.loads(invoke("rule", "--json", "AVA105").stdout)
    [row] = [row for row in json.loads(invoke("rules", "--json").stdout) if row["code"] == "AVA105"]
    assert {key: value for key, value in document.items() if key != "documentation"} == row
    assert document["documentation"].startswith("What it checks")
    every = json.loads(invoke("rule", "--all", "--json").stdout)
    assert [entry["code"] for entry in every] == list(rules())


def test_rule_wants_a_code_or_all(invoke):
    assert invoke("rule").exit_code == 2
    assert invoke("rule", "--all", "AVA105").exit_code == 2

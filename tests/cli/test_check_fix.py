"""``check --fix`` runs check's own pipeline after fixing: every output option holds, and check and
``fix`` count the same findings the same way (a finding a fix creates and then fixes is not counted)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from avalint.cli import cli

CORPUS = Path(__file__).resolve().parents[2] / "corpus" / "invalid"
WELD = "AVA206_coincident_vertices.ava"
OVERRUN = "AVA301_overrun_stream_packed.ava"


def run(*args):
    return CliRunner().invoke(cli, [*args], catch_exceptions=False)


@pytest.fixture
def files(project):
    for name in (WELD, OVERRUN):
        shutil.copy(CORPUS / name, project / name)
    return project


def test_check_fix_writes_sarif_to_the_output_file(files):
    result = run("check", "--isolated", "--fix", "--output-format", "sarif", "-o", "out.sarif", ".")
    document = json.loads((files / "out.sarif").read_text(encoding="utf-8"))
    results = document["runs"][0]["results"]
    assert sorted(r["ruleId"] for r in results) == ["AVA206", "AVA206"]  # the unsafe ones remain
    assert "AVA206" not in result.stdout


def test_check_fix_json_is_checks_array_of_what_remains(files):
    result = run("check", "--isolated", "--fix", "--output-format", "json", ".")
    remaining = json.loads(result.stdout)
    assert isinstance(remaining, list)
    assert [d["code"] for d in remaining] == ["AVA206", "AVA206"]
    assert all(d["file"] == WELD for d in remaining)


def test_check_fix_honours_statistics(files):
    result = run("check", "--isolated", "--fix", "--statistics", ".")
    assert re.search(r"^\s*2\s+AVA206", result.stdout, re.MULTILINE), result.stdout
    assert "vertex 4" not in result.stdout


def test_check_fix_text_is_text_not_concise(files):
    result = run("check", "--isolated", "--fix", "--output-format", "text", ".")
    assert f"{WELD}:0x3d:" not in result.stdout  # concise's file:offset: lines
    assert "AVA206 coincident-vertices" in result.stdout and "fix (unsafe)" in result.stdout


def test_check_fix_exit_non_zero_on_fix(files):
    assert run("check", "--isolated", "--fix", "--exit-zero", ".").exit_code == 0
    shutil.copy(CORPUS / OVERRUN, files / OVERRUN)
    fixing = ("check", "--isolated", "--fix", "--exit-non-zero-on-fix", "--select", "AVA301,AVA303", ".")
    assert run(*fixing).exit_code == 1  # fixed, nothing remains
    assert run(*fixing).exit_code == 0  # nothing to fix


def test_check_fix_only_reports_nothing_that_remains(files):
    result = run("check", "--isolated", "--fix-only", "--output-format", "json", ".")
    assert result.exit_code == 0 and result.stdout == ""


def _check_counts(name: str, unsafe: bool) -> int:
    flags = ["--unsafe-fixes"] if unsafe else []
    text = run("check", "--isolated", *flags, name).stdout
    found = re.search(r"(\d+) fixable with `avalint fix", text)
    return int(found.group(1)) if found else 0


def test_weld_counts_as_check_offers_it(files):
    offered = re.search(r"(\d+) fixable with `avalint fix --unsafe-fixes`", run("check", "--isolated", WELD).stdout)
    assert offered is not None
    said = run("fix", "--isolated", "--unsafe-fixes", "--check", WELD).stderr
    assert f"{offered.group(1)} findings would be fixed" in said, said
    assert "AVA205" not in said  # the unused vertices the weld leaves, and fixes, were never in the file


def test_overrun_counts_by_the_codes_check_names(files):
    assert _check_counts(OVERRUN, unsafe=False) == 3
    said = run("fix", "--isolated", "--check", OVERRUN).stderr
    assert "3 findings (AVA301 rle-overrun x2, AVA303 rle-truncated)" in said, said


def test_fix_on_clean_files_says_nothing_to_fix(files):
    run("fix", "--isolated", "--unsafe-fixes", ".")
    said = run("fix", "--isolated", ".").stderr
    assert "nothing to fix in 2 files" in said, said


def test_fix_refusing_a_damaged_file_mentions_salvage(project):
    shutil.copy(CORPUS / "AVA103_cut_in_end_id.ava", project / "cut.ava")
    said = run("fix", "--isolated", "cut.ava").stderr
    assert "not fixed" in said and "--salvage" in said, said


def test_diff_of_a_stream_exact_texture_claims_no_padding(files):
    out = run("fix", "--isolated", "--diff", OVERRUN).stdout
    assert "padded with zeros" not in out, out
    assert "/patches/0/texture" in out


def test_fix_json_counts_as_check_does(files):
    document = json.loads(run("fix", "--isolated", "--unsafe-fixes", "--check", "--output-format", "json", ".").stdout)
    by_file = {entry["file"]: entry for entry in document["files"]}
    assert by_file[WELD]["findings_fixed"] == [{"code": "AVA206", "rule": "coincident-vertices", "count": 2}]
    assert [(e["code"], e["count"]) for e in by_file[OVERRUN]["findings_fixed"]] == [("AVA301", 2), ("AVA303", 1)]
    assert document["fixed"] == 5
